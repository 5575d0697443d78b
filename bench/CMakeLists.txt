find_package(benchmark REQUIRED)
add_executable(tspace_bench bench_tangents.cpp)
target_link_libraries(tspace_bench PRIVATE tspace::tspace benchmark::benchmark)
tspace_warnings(tspace_bench)

add_executable(tspace_bench_encode bench_encode.cpp)
target_link_libraries(tspace_bench_encode PRIVATE tspace::tspace benchmark::benchmark)
tspace_warnings(tspace_bench_encode)

# Loading an OBJ and writing the CLI's text lines (tspace/obj.hpp: tinyobjloader).
add_executable(tspace_bench_obj bench_obj.cpp)
target_link_libraries(tspace_bench_obj PRIVATE tspace::obj benchmark::benchmark)
tspace_warnings(tspace_bench_obj)

# The accuracy-vs-time benchmark (tools/accuracy_vs_time.sh): tspace methods, Assimp when installed.
find_package(assimp QUIET)
add_executable(tspace_accuracy_vs_time accuracy_vs_time.cpp)
target_link_libraries(tspace_accuracy_vs_time PRIVATE tspace::obj benchmark::benchmark)
target_compile_definitions(tspace_accuracy_vs_time PRIVATE TSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(assimp_FOUND)
  target_link_libraries(tspace_accuracy_vs_time PRIVATE assimp::assimp)
  target_compile_definitions(tspace_accuracy_vs_time PRIVATE TSPACE_HAVE_ASSIMP=1)
endif()
tspace_warnings(tspace_accuracy_vs_time)
