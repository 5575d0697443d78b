find_package(doctest CONFIG REQUIRED)
include(doctest)

set(TSPACE_TEST_SOURCES
  main.cpp
  test_triangle.cpp
  test_basis.cpp
  test_accumulate.cpp
  test_simd.cpp
  test_lab.cpp
  test_analytic.cpp
  test_real_meshes.cpp
  test_obj.cpp
  test_cli.cpp
  test_mikktspace.cpp
  test_gltf.cpp
  test_encode.cpp
  test_normalmap_cli.cpp
  test_stability.cpp
  test_invariants.cpp
  test_workspace.cpp
  test_unused_vertices.cpp
  test_example_scene.cpp
)
# tspace's entry points compiled once (cmake/entry_points.cpp) for both test executables and the fuzz replays,
# which build with TSPACE_SEPARATE_COMPILATION: a test file then compiles only the detail passes it calls itself.
add_library(tspace_test_library OBJECT ${PROJECT_SOURCE_DIR}/cmake/entry_points.cpp)
target_link_libraries(tspace_test_library PUBLIC tspace::tspace)
target_compile_definitions(tspace_test_library PUBLIC TSPACE_SEPARATE_COMPILATION)
tspace_warnings(tspace_test_library)

add_executable(tspace_tests ${TSPACE_TEST_SOURCES})
target_link_libraries(tspace_tests PRIVATE tspace_test_library tspace::obj tspace::gltf doctest::doctest PkgConfig::STB ZLIB::ZLIB)
target_compile_definitions(tspace_tests PRIVATE
  TSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TSPACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  TSPACE_CLI="$<TARGET_FILE:tspace_cli>")
add_dependencies(tspace_tests tspace_cli)
target_include_directories(tspace_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)  # the example's scene code
tspace_warnings(tspace_tests)
doctest_discover_tests(tspace_tests)

# MikkTSpace's threads refused by the system (tests/thread_refusal.cpp interposes pthread_create, as the
# sanitizer runtimes do too: so its own executable, and not in the sanitizer build).
if(NOT TSPACE_SANITIZE)
  add_executable(tspace_thread_refusal_tests main.cpp thread_refusal.cpp)
  target_link_libraries(tspace_thread_refusal_tests PRIVATE tspace_test_library doctest::doctest ${CMAKE_DL_LIBS})
  tspace_warnings(tspace_thread_refusal_tests)
  doctest_discover_tests(tspace_thread_refusal_tests)
endif()

# Workspace reuse allocates nothing (tests/allocation_count.cpp replaces global operator new through
# heap_counting.hpp, as the sanitizer runtimes do too: so its own executable, and not in the sanitizer build).
if(NOT TSPACE_SANITIZE)
  add_executable(tspace_allocation_tests main.cpp allocation_count.cpp)
  target_link_libraries(tspace_allocation_tests PRIVATE tspace_test_library doctest::doctest)
  tspace_warnings(tspace_allocation_tests)
  doctest_discover_tests(tspace_allocation_tests)
endif()

# The fixture generator (tools/make_fixtures.sh runs it; it writes files, it tests nothing).
add_executable(tspace_make_fixtures ${PROJECT_SOURCE_DIR}/tools/make_fixtures.cpp)
target_link_libraries(tspace_make_fixtures PRIVATE tspace::obj doctest::doctest)
target_compile_definitions(tspace_make_fixtures PRIVATE TSPACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
tspace_warnings(tspace_make_fixtures)

# A downstream project built both ways (add_subdirectory and an installed find_package).
foreach(mode subdirectory find_package)
  add_test(NAME consumer_${mode}
           COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DSOURCE=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_${mode} -DMESH=${PROJECT_SOURCE_DIR}/data/spot.obj
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check.cmake)
endforeach()

# The example against a real OpenGL driver (Mesa llvmpipe via EGL surfaceless; tools/setup.sh installs
# libepoxy-dev, libegl-dev, libglfw3-dev and Mesa): its shaders, its frames against the CPU reference, and the
# normal_map_plane executable.
if(TARGET normal_map_plane)
  add_executable(tspace_gl_tests main.cpp test_gl_shaders.cpp test_gl_frames.cpp)
  target_link_libraries(tspace_gl_tests PRIVATE tspace_test_library tspace::obj doctest::doctest PkgConfig::EPOXY PkgConfig::STB)
  target_include_directories(tspace_gl_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  target_compile_definitions(tspace_gl_tests PRIVATE
    TSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    NORMAL_MAP_PLANE="$<TARGET_FILE:normal_map_plane>")
  add_dependencies(tspace_gl_tests normal_map_plane)
  tspace_warnings(tspace_gl_tests)
  # Mesa's own allocations are not ours to leak-check.
  doctest_discover_tests(tspace_gl_tests PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
