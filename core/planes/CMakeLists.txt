# Layer 'planes': plane detection with PCL sample consensus, association across lines.
# PCL headers are included only in plane_detection.cc and its internal helpers
# (plane_detection_grids.h: PCL's point types only; plane_model.h: PCL's plane model).
boresight_add_library(boresight_planes
  SOURCES plane_detection.cc plane_detection_grids.cc plane_association.cc
  DEPS boresight_geometry boresight_util Eigen3::Eigen
  PRIVATE_DEPS pcl_common pcl_sample_consensus pcl_segmentation pcl_filters pcl_kdtree
               pcl_search)
