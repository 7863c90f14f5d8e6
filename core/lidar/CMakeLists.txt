# Layer 'lidar': Velodyne pcap decoding and encoding, NMEA, GPS time, PCD sweeps, ROS 1 and
# ROS 2 bags.
boresight_add_library(boresight_lidar
  SOURCES velodyne_packet.cc nmea.cc velodyne_writer.cc pcap_stream.cc velodyne_decoder.cc
    lidar_reader.cc point_fields.cc pcd.cc pcd_sweeps.cc ros_serialization.cc ros_messages.cc
    ros_message_types.cc ros_bag_source.cc ros_bag.cc ros2_bag.cc ros_bag_readers.cc
    ros_bag_poses.cc
  DEPS boresight_geometry boresight_util
  PRIVATE_DEPS PkgConfig::PCAP SQLite::SQLite3 yaml-cpp)
if(BORESIGHT_HAVE_ROSBAG)
  target_link_libraries(boresight_lidar PRIVATE boresight_rosbag)
endif()
