add_library(sketchbone_deform
  cut_cylinders.cpp
  gltf_export.cpp
  intersections.cpp
  pose_fit.cpp
  meet.cpp
  resolve.cpp
  silhouette.cpp
  skeleton_tree.cpp
  skinning.cpp
)
add_library(sketchbone::deform ALIAS sketchbone_deform)
target_compile_options(sketchbone_deform PRIVATE ${SKETCHBONE_WARNINGS})
# Ceres and tinygltf stay private to deform: no public header includes them.
target_link_libraries(sketchbone_deform
  PUBLIC sketchbone::skeleton
  PRIVATE nlohmann_json::nlohmann_json Ceres::ceres TinyGLTF::TinyGLTF)
