# Fuzz targets. With TSPACE_BUILD_FUZZ (clang): libFuzzer executables fuzz_<name>. With the tests: replay_<name>
# executables that run the seed corpus and every saved regression once, registered with CTest.
set(TSPACE_FUZZ_TARGETS generate obj_cli)
foreach(name ${TSPACE_FUZZ_TARGETS})
  if(TSPACE_BUILD_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE tspace::obj tspace::gltf)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endif()
  if(TSPACE_BUILD_TESTS)
    add_executable(replay_${name} fuzz_${name}.cpp replay_main.cpp)
    # tspace's entry points compiled once for all test executables (cmake/entry_points.cpp)
    target_link_libraries(replay_${name} PRIVATE tspace_test_library tspace::obj tspace::gltf)
    tspace_warnings(replay_${name})
    add_test(NAME fuzz_replay_${name}
             COMMAND replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
endforeach()
