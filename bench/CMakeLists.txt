find_package(benchmark REQUIRED)
add_executable(tspace_bench bench_tangents.cpp)
target_link_libraries(tspace_bench PRIVATE tspace::tspace benchmark::benchmark)
tspace_warnings(tspace_bench)

add_executable(tspace_bench_encode bench_encode.cpp)
target_link_libraries(tspace_bench_encode PRIVATE tspace::tspace benchmark::benchmark)
tspace_warnings(tspace_bench_encode)
