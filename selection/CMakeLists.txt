add_library(sketchbone_selection
  anchors.cpp
  atomic_file.cpp
  camera.cpp
  end_planes.cpp
  geodesic.cpp
  input_file.cpp
  mesh.cpp
  mesh_index.cpp
  mesh_readers.cpp
  one_stroke.cpp
  output_folder.cpp
  pca.cpp
  plane_cut.cpp
  plane_dp.cpp
  ray_caster.cpp
  region.cpp
  shapes.cpp
  surface_stroke.cpp
  two_stroke.cpp
)
add_library(sketchbone::selection ALIAS sketchbone_selection)
target_include_directories(sketchbone_selection PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(sketchbone_selection PRIVATE ${SKETCHBONE_WARNINGS})
target_compile_definitions(sketchbone_selection PUBLIC _USE_MATH_DEFINES)
target_link_libraries(sketchbone_selection
  PUBLIC OpenMeshCore Eigen3::Eigen
  PRIVATE embree)
