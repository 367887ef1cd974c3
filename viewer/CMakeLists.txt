add_executable(sketchbone main.cpp)
target_compile_options(sketchbone PRIVATE ${SKETCHBONE_WARNINGS})
target_link_libraries(sketchbone PRIVATE sketchbone::deform CLI11::CLI11)
