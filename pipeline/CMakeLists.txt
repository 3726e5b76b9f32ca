add_library(rfeps_pipeline
  neighbourhood.cpp
  orient_normals.cpp
  pca_normals.cpp
  ray_parity.cpp
  denoise.cpp
  edge_zone.cpp
  normal_regularization.cpp
  refine_points.cpp
  edge_points.cpp
  perturb_normals.cpp
  consolidate.cpp
  outlier_removal.cpp
  resolution.cpp
  base_surface.cpp
  base_surface_cgal.cpp
  power_diagram.cpp
  mesh_check.cpp
  mesh_repair.cpp
  feature_lines.cpp
  reconstruct.cpp
)
add_library(rfeps::pipeline ALIAS rfeps_pipeline)
target_link_libraries(rfeps_pipeline
  PUBLIC rfeps::core
  PRIVATE CGAL::CGAL Open3D::Open3D OpenMP::OpenMP_CXX)
