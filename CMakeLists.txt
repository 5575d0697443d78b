cmake_minimum_required(VERSION 3.16)
project(tspace VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only C++17 tangent frames for normal mapping")

if(CMAKE_VERSION VERSION_LESS 3.21)
  string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" PROJECT_IS_TOP_LEVEL)
endif()

option(TSPACE_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(TSPACE_BUILD_CLI "Build the tspace command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(TSPACE_BUILD_BENCH "Build the benchmarks (Google Benchmark)" OFF)
option(TSPACE_WERROR "Treat warnings as errors" ${PROJECT_IS_TOP_LEVEL})
option(TSPACE_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TSPACE_BUILD_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(TSPACE_BUILD_EXAMPLES "Build the GL example normal_map_plane (GLFW, libepoxy)" ${PROJECT_IS_TOP_LEVEL})

if(TSPACE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(glm CONFIG REQUIRED)
find_package(Threads REQUIRED)  # the optional parallel MikkTSpace path uses std::thread

# The library: headers only, GLM only.
add_library(tspace INTERFACE)
add_library(tspace::tspace ALIAS tspace)
target_include_directories(tspace INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tspace INTERFACE cxx_std_17)
target_link_libraries(tspace INTERFACE glm::glm Threads::Threads)

# Adapter targets: tspace::NAME = tspace plus the one library its header needs (Debian ships both as
# shared libraries). tspace::obj for tspace/obj.hpp (tinyobjloader), tspace::gltf for tspace/gltf.hpp (tinygltf).
function(tspace_adapter name dependency)
  add_library(tspace_${name} INTERFACE)
  add_library(tspace::${name} ALIAS tspace_${name})
  set_target_properties(tspace_${name} PROPERTIES EXPORT_NAME ${name})
  target_link_libraries(tspace_${name} INTERFACE tspace ${dependency})
endfunction()
find_package(tinyobjloader CONFIG QUIET)
if(tinyobjloader_FOUND)
  tspace_adapter(obj tinyobjloader::tinyobjloader)
endif()
find_package(TinyGLTF CONFIG QUIET)
if(TinyGLTF_FOUND)
  tspace_adapter(gltf TinyGLTF::TinyGLTF)
endif()

function(tspace_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${TSPACE_WERROR}>:-Werror>)
  endif()
endfunction()

if(TSPACE_BUILD_CLI)
  if(NOT tinyobjloader_FOUND OR NOT TinyGLTF_FOUND)
    message(FATAL_ERROR "the tspace CLI needs tinyobjloader and tinygltf (apt-get install libtinyobjloader-dev libtinygltf-dev)")
  endif()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # Debian's libstb-dev: PNG for tspace normalmap
  find_package(ZLIB REQUIRED)  # zlib1g-dev: 16-bit PNGs, which stb cannot write
  add_executable(tspace_cli cli/main.cpp cli/normalmap.cpp)
  set_target_properties(tspace_cli PROPERTIES OUTPUT_NAME tspace)
  target_link_libraries(tspace_cli PRIVATE tspace::obj tspace::gltf PkgConfig::STB ZLIB::ZLIB)
  tspace_warnings(tspace_cli)
endif()

if(TSPACE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(TSPACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(TSPACE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(TSPACE_BUILD_FUZZ OR TSPACE_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()

# Install + package config so that find_package(tspace CONFIG) works.
include(CMakePackageConfigHelpers)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS tspace EXPORT tspaceTargets)
install(EXPORT tspaceTargets NAMESPACE tspace:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/tspace)
if(TARGET tspace_obj)
  # Exported on its own so consumers without tinyobjloader can still find_package(tspace).
  install(TARGETS tspace_obj EXPORT tspaceObjTargets)
  install(EXPORT tspaceObjTargets NAMESPACE tspace:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/tspace)
endif()
if(TARGET tspace_gltf)
  install(TARGETS tspace_gltf EXPORT tspaceGltfTargets)
  install(EXPORT tspaceGltfTargets NAMESPACE tspace:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/tspace)
endif()
configure_package_config_file(cmake/tspaceConfig.cmake.in ${PROJECT_BINARY_DIR}/tspaceConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/tspace)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tspaceConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/tspaceConfig.cmake ${PROJECT_BINARY_DIR}/tspaceConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/tspace)
if(TARGET tspace_cli)
  install(TARGETS tspace_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
