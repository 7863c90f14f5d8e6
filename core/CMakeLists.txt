# The Qt-free, VTK-free core. One static library per layer; each layer may depend only
# on the layers listed before it.
add_subdirectory(util)          # errors, progress/cancel interface, atomic files, checksums
add_subdirectory(geometry)      # rotations, rigid transforms, extrinsics, geodesy (GeographicLib)
add_subdirectory(nav)           # INS trajectories: SBET I/O, interpolation in the local frame
add_subdirectory(lidar)         # LiDAR recordings: Velodyne pcap decoding, NMEA, GPS time
add_subdirectory(flight)        # the flight manifest and loading points with their poses
add_subdirectory(sim)           # simulated flights written as real pcap + SBET files
add_subdirectory(segmentation)  # flight lines from the trajectory
add_subdirectory(planes)        # plane detection (PCL) and association across lines
add_subdirectory(calibration)   # the Ceres solver, covariance, observability
add_subdirectory(qa)            # strip-alignment QA: difference maps and profiles
add_subdirectory(pipeline)      # the controller that runs it all, and the exported files
