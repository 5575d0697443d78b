# The GL example: GLFW for the window, libepoxy for GL and EGL (tools/setup.sh installs libglfw3-dev,
# libepoxy-dev, libegl-dev and Mesa), stb for the PNG screenshot.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET GLOBAL epoxy)  # GLOBAL: tests/ links it too
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
add_executable(normal_map_plane normal_map_plane.cpp)
target_link_libraries(normal_map_plane PRIVATE tspace::obj PkgConfig::GLFW PkgConfig::EPOXY PkgConfig::STB)
target_compile_definitions(normal_map_plane PRIVATE TSPACE_EXAMPLE_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes")
tspace_warnings(normal_map_plane)
