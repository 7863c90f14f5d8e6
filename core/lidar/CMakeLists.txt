# Layer 'lidar': sources are added by its implementation.
