line_cloud.voxel_size_m: 0.1
