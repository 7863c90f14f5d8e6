#!/usr/bin/env python3
"""Writes python_rosbag_ouster.bag with Debian's python3-rosbag (an independent ROS 1 bag
writer: genpy serialises the messages from their definitions, rosbag writes bz2 chunks).

    apt-get install python3-rosbag && /usr/bin/python3 make_python_bag.py

The known answers tests/core/lidar/ros_bag_test.cc checks:
  /os_cloud_node/points  sensor_msgs/PointCloud2, 3 messages x 64 points, Ouster layout
                         (x y z intensity: float32, t: uint32 ns after the header stamp,
                         reflectivity, ring: uint16); stamps 1750000000.0 + 0.1 k s;
                         point i of message k: x = 10 + i * 0.25, y = -2 + k, z = 1.5,
                         t = i * 1562500 ns (64 points over 0.1 s), ring = i % 16,
                         intensity = i; point 7 of message 1 is NaN (an organised hole).
  /odom                  nav_msgs/Odometry odom -> base_link, 50 Hz from 1749999999.9 s
                         for 0.6 s (31 messages), x = 2 t (2 m/s east), yaw 0.
  /tf                    tf2_msgs/TFMessage, the same poses as map -> base_link plus a
                         static-looking base_link -> os_sensor in every message.
"""
import os
import struct

import genpy
import genpy.dynamic
import rosbag

SEP = "=" * 80 + "\n"
HEADER = "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n"
POINT_FIELD = ("MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\n"
               "uint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\n"
               "uint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n")
GEOMETRY = {
    "Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    "Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "Pose": "Point position\nQuaternion orientation\n",
    "Transform": "Vector3 translation\nQuaternion rotation\n",
    "PoseWithCovariance": "Pose pose\nfloat64[36] covariance\n",
    "Twist": "Vector3 linear\nVector3 angular\n",
    "TwistWithCovariance": "Twist twist\nfloat64[36] covariance\n",
    "TransformStamped": "Header header\nstring child_frame_id\nTransform transform\n",
}


def geometry(*names):
    return "".join(SEP + "MSG: geometry_msgs/" + n + "\n" + GEOMETRY[n] for n in names)


CLOUD = ("Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
         "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n" + SEP + HEADER +
         SEP + POINT_FIELD)
ODOM = ("Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n" + SEP + HEADER +
        geometry("PoseWithCovariance", "Pose", "Point", "Quaternion", "TwistWithCovariance",
                 "Twist", "Vector3"))
TF = ("geometry_msgs/TransformStamped[] transforms\n" + SEP + HEADER +
      geometry("TransformStamped", "Transform", "Vector3", "Quaternion"))

classes = {}
classes.update(genpy.dynamic.generate_dynamic("sensor_msgs/PointCloud2", CLOUD))
classes.update(genpy.dynamic.generate_dynamic("nav_msgs/Odometry", ODOM))
classes.update(genpy.dynamic.generate_dynamic("tf2_msgs/TFMessage", TF))
PointCloud2 = classes["sensor_msgs/PointCloud2"]
PointField = classes["sensor_msgs/PointField"]
Odometry = classes["nav_msgs/Odometry"]
TFMessage = classes["tf2_msgs/TFMessage"]
TransformStamped = classes["geometry_msgs/TransformStamped"]

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "python_rosbag_ouster.bag")
bag = rosbag.Bag(out, "w", compression=rosbag.Compression.BZ2)
t0_ns = 1750000000 * 10**9
for k in range(3):
    stamp = genpy.Time(secs=(t0_ns + k * 10**8) // 10**9, nsecs=(t0_ns + k * 10**8) % 10**9)
    msg = PointCloud2()
    msg.header.seq = k
    msg.header.stamp = stamp
    msg.header.frame_id = "os_sensor"
    msg.height, msg.width = 1, 64
    layout = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("t", 16, 6),
              ("reflectivity", 20, 4), ("ring", 22, 4)]
    msg.fields = [PointField(name=n, offset=o, datatype=d, count=1) for n, o, d in layout]
    msg.is_bigendian = False
    msg.point_step = 24
    msg.row_step = 24 * 64
    data = b""
    for i in range(64):
        x = float("nan") if (k == 1 and i == 7) else 10 + i * 0.25
        data += struct.pack("<ffffIHH", x, -2.0 + k, 1.5, float(i), i * 1562500, 100 + i, i % 16)
    msg.data = data
    msg.is_dense = False
    bag.write("/os_cloud_node/points", msg, stamp)

for j in range(31):
    ns = t0_ns - 10**8 + j * 2 * 10**7
    stamp = genpy.Time(secs=ns // 10**9, nsecs=ns % 10**9)
    t = (ns - t0_ns) * 1e-9
    odom = Odometry()
    odom.header.seq = j
    odom.header.stamp = stamp
    odom.header.frame_id = "odom"
    odom.child_frame_id = "base_link"
    odom.pose.pose.position.x = 2.0 * t
    odom.pose.pose.position.z = 30.0
    odom.pose.pose.orientation.w = 1.0
    bag.write("/odom", odom, stamp)
    body = TransformStamped()
    body.header.stamp = stamp
    body.header.frame_id = "map"
    body.child_frame_id = "base_link"
    body.transform.translation.x = 2.0 * t
    body.transform.translation.z = 30.0
    body.transform.rotation.w = 1.0
    sensor = TransformStamped()
    sensor.header.stamp = stamp
    sensor.header.frame_id = "base_link"
    sensor.child_frame_id = "os_sensor"
    sensor.transform.rotation.w = 1.0
    bag.write("/tf", TFMessage(transforms=[sensor, body]), stamp)
bag.close()
print(out, os.path.getsize(out), "bytes")
