# Fuzz targets. With TSPACE_BUILD_FUZZ (clang): libFuzzer executables fuzz_<name>. With the tests: replay_<name>
# executables that run the seed corpus and every saved regression once, registered with CTest.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(ZLIB REQUIRED)

# tspace_fuzz(NAME LIBRARIES ... [SOURCES ...] [FUZZ_SOURCES ...] [REPLAY_LIBRARIES ...]): fuzz_NAME.cpp with
# SOURCES in both executables; FUZZ_SOURCES in the libFuzzer one only, REPLAY_LIBRARIES in the replay only.
function(tspace_fuzz name)
  cmake_parse_arguments(F "" "" "LIBRARIES;SOURCES;FUZZ_SOURCES;REPLAY_LIBRARIES" ${ARGN})
  if(TSPACE_BUILD_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp ${F_SOURCES} ${F_FUZZ_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE ${F_LIBRARIES})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endif()
  if(TSPACE_BUILD_TESTS)
    add_executable(replay_${name} fuzz_${name}.cpp ${F_SOURCES} replay_main.cpp)
    # tspace's entry points compiled once for all test executables (cmake/entry_points.cpp)
    target_link_libraries(replay_${name} PRIVATE tspace_test_library ${F_LIBRARIES} ${F_REPLAY_LIBRARIES})
    tspace_warnings(replay_${name})
    add_test(NAME fuzz_replay_${name}
             COMMAND replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
endfunction()

tspace_fuzz(generate LIBRARIES tspace::obj tspace::gltf)
tspace_fuzz(obj_cli LIBRARIES tspace::obj tspace::gltf)
# The CLI's normalmap code, reading PNGs through stb (Debian's libstb-dev). The libFuzzer build compiles stb's
# decoders in from Debian's header (stb_implementation.cpp) so that the sanitizers instrument them; the replay
# links Debian's libstb, as the CLI does.
tspace_fuzz(normalmap_cli SOURCES ${PROJECT_SOURCE_DIR}/cli/normalmap.cpp LIBRARIES tspace::tspace ZLIB::ZLIB
            FUZZ_SOURCES stb_implementation.cpp REPLAY_LIBRARIES PkgConfig::STB)
if(TSPACE_BUILD_FUZZ)
  target_include_directories(fuzz_normalmap_cli PRIVATE ${STB_INCLUDE_DIRS})
  # stb copies a zero-length first IDAT into its still-null buffer (memcpy(NULL, p, 0), stbi__getn): UB by the
  # letter, no byte touched, and not ours to change; every other check stays on inside stb.
  set_source_files_properties(stb_implementation.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=nonnull-attribute)
endif()
