find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# The renderer the window and the headless pictures share (OpenGL stays in viewer/).
add_library(sketchbone_render scene.cpp renderer.cpp offscreen.cpp app.cpp)
add_library(sketchbone::render ALIAS sketchbone_render)
target_compile_options(sketchbone_render PRIVATE ${SKETCHBONE_WARNINGS})
target_include_directories(sketchbone_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sketchbone_render PUBLIC sketchbone::session nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::EPOXY PkgConfig::STB)

# The window: GLFW and Dear ImGui (Debian's libimgui.a holds the GLFW and OpenGL 3 backends).
find_package(glfw3 3.3 REQUIRED CONFIG)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

add_executable(sketchbone main.cpp window.cpp)
target_compile_options(sketchbone PRIVATE ${SKETCHBONE_WARNINGS})
target_link_libraries(sketchbone PRIVATE sketchbone::session sketchbone::render CLI11::CLI11
  PkgConfig::EPOXY PkgConfig::IMGUI glfw)
target_compile_definitions(sketchbone PRIVATE SKETCHBONE_VERSION="${PROJECT_VERSION}")
