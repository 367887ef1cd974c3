add_library(sketchbone_skeleton
  joints.cpp
  rig.cpp
)
add_library(sketchbone::skeleton ALIAS sketchbone_skeleton)
target_compile_options(sketchbone_skeleton PRIVATE ${SKETCHBONE_WARNINGS})
target_link_libraries(sketchbone_skeleton PUBLIC sketchbone::selection)
