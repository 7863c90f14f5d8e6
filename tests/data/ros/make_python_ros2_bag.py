#!/usr/bin/env python3
"""Writes the ROS 2 bag python_sqlite_ros2/ with nothing but Python's standard library: the
rosbag2 sqlite3 schema through the sqlite3 module, every message CDR-encoded by hand with
struct from the ROS 2 message definitions (encapsulation header, alignment of each scalar to
its size counted from the end of that header, strings with their NUL). Independent of
boresight's writer, so that its ROS 2 reader is checked against a bag it did not write.

    python3 make_python_ros2_bag.py

The messages are inserted topic by topic, not in time order, and the file has no index on
timestamp (the reader must sort). The known answers tests/core/lidar/ros2_bag_test.cc checks:
  /hesai/pandar    sensor_msgs/msg/PointCloud2, 3 messages x 32 points, Hesai layout
                   (x y z intensity: float32, timestamp: float64 absolute Unix s, ring: uint16);
                   stamps T0 + 0.1 k; point i of message k: x = 5 + 0.5 i, y = 1 - k,
                   z = -0.75, intensity = i, ring = i % 32, timestamp = T0 + 0.1 k + i / 320.
  /odom            nav_msgs/msg/Odometry odom -> base_link, 50 Hz from T0 - 0.1 s for 0.6 s
                   (31 messages): x = 2 (t - T0), y = 0.5, z = 10, yaw 30 deg.
  /tf              tf2_msgs/msg/TFMessage: the same poses as map -> base_link, plus
                   base_link -> lidar (0.1, 0, -0.2) in every message.
  /fix             sensor_msgs/msg/NavSatFix, 10 Hz from T0 - 0.1 s (7 messages): latitude 31,
                   longitude 121 + the angle of 2 (t - T0) m east, altitude 20 m.
  /imu             sensor_msgs/msg/Imu, 100 Hz from T0 - 0.1 s (61 messages), yaw 30 deg.
  /pose_be         geometry_msgs/msg/PoseStamped in big-endian CDR, 3 messages at T0 + 0.2 k:
                   position (1.25 + k, -2.5, 3.75), identity orientation, frame map.
T0 = 1750000000 Unix s.
"""
import math
import os
import sqlite3
import struct

T0 = 1750000000
NAME = "python_sqlite_ros2"
HERE = os.path.dirname(os.path.abspath(__file__))
FOLDER = os.path.join(HERE, NAME)


class Cdr:
    def __init__(self, big_endian=False):
        self.order = ">" if big_endian else "<"
        self.data = bytearray(b"\x00\x00\x00\x00" if big_endian else b"\x00\x01\x00\x00")

    def put(self, fmt, *values):
        size = struct.calcsize("<" + fmt.lstrip("0123456789"))
        while (len(self.data) - 4) % size:
            self.data.append(0)
        self.data += struct.pack(self.order + fmt, *values)

    def string(self, text):
        raw = text.encode() + b"\x00"
        self.put("I", len(raw))
        self.data += raw

    def header(self, ns, frame):
        self.put("i", ns // 1000000000)
        self.put("I", ns % 1000000000)
        self.string(frame)


def ns_of(seconds_after_t0):
    return T0 * 1000000000 + round(seconds_after_t0 * 1e9)


def yaw_quaternion(deg):
    half = math.radians(deg) / 2
    return (0.0, 0.0, math.sin(half), math.cos(half))


def cloud(k):
    stamp = ns_of(0.1 * k)
    points = bytearray()
    for i in range(32):
        points += struct.pack("<ffffdH", 5 + 0.5 * i, 1.0 - k, -0.75, float(i),
                              T0 + 0.1 * k + i / 320.0, i % 32)
    c = Cdr()
    c.header(stamp, "hesai_lidar")
    c.put("I", 1)  # height
    c.put("I", 32)  # width
    fields = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("timestamp", 16, 8),
              ("ring", 24, 4)]
    c.put("I", len(fields))
    for name, offset, datatype in fields:
        c.string(name)
        c.put("I", offset)
        c.put("B", datatype)
        c.put("I", 1)
    c.put("B", 0)  # is_bigendian
    c.put("I", 26)  # point_step
    c.put("I", 26 * 32)  # row_step
    c.put("I", len(points))
    c.data += points
    c.put("B", 1)  # is_dense
    return stamp, bytes(c.data)


def pose_at(t):
    return (2.0 * t, 0.5, 10.0), yaw_quaternion(30.0)


def odometry(j):
    t = -0.1 + 0.02 * j
    position, q = pose_at(t)
    c = Cdr()
    c.header(ns_of(t), "odom")
    c.string("base_link")
    c.put("3d", *position)
    c.put("4d", *q)
    c.put("36d", *([0.0] * 36))
    c.put("6d", *([0.0] * 6))
    c.put("36d", *([0.0] * 36))
    return ns_of(t), bytes(c.data)


def transform(c, ns, parent, child, translation, q):
    c.header(ns, parent)
    c.string(child)
    c.put("3d", *translation)
    c.put("4d", *q)


def tf(j):
    t = -0.1 + 0.02 * j
    position, q = pose_at(t)
    c = Cdr()
    c.put("I", 2)
    transform(c, ns_of(t), "map", "base_link", position, q)
    transform(c, ns_of(t), "base_link", "lidar", (0.1, 0.0, -0.2), (0.0, 0.0, 0.0, 1.0))
    return ns_of(t), bytes(c.data)


def navsatfix(j):
    t = -0.1 + 0.1 * j
    a = 6378137.0
    f = 1 / 298.257223563
    e2 = f * (2 - f)
    lat = math.radians(31.0)
    prime_vertical_m = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
    # The parallel through the fix, 20 m above the ellipsoid, has radius (N + h) cos(lat).
    longitude = 121.0 + math.degrees(2.0 * t / ((prime_vertical_m + 20.0) * math.cos(lat)))
    c = Cdr()
    c.header(ns_of(t), "gnss")
    c.put("b", 0)  # status: STATUS_FIX
    c.put("H", 1)  # service: SERVICE_GPS
    c.put("d", 31.0)
    c.put("d", longitude)
    c.put("d", 20.0)
    c.put("9d", 0.0004, 0, 0, 0, 0.0004, 0, 0, 0, 0.0009)
    c.put("B", 2)  # COVARIANCE_TYPE_DIAGONAL_KNOWN
    return ns_of(t), bytes(c.data)


def imu(j):
    t = -0.1 + 0.01 * j
    c = Cdr()
    c.header(ns_of(t), "imu_link")
    c.put("4d", *yaw_quaternion(30.0))
    c.put("9d", 0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01)
    c.put("3d", 0.0, 0.0, 0.0)
    c.put("9d", *([0.0] * 9))
    c.put("3d", 0.0, 0.0, 9.81)
    c.put("9d", *([0.0] * 9))
    return ns_of(t), bytes(c.data)


def pose_big_endian(k):
    c = Cdr(big_endian=True)
    c.header(ns_of(0.2 * k), "map")
    c.put("3d", 1.25 + k, -2.5, 3.75)
    c.put("4d", 0.0, 0.0, 0.0, 1.0)
    return ns_of(0.2 * k), bytes(c.data)


TOPICS = [
    ("/hesai/pandar", "sensor_msgs/msg/PointCloud2", [cloud(k) for k in range(3)]),
    ("/odom", "nav_msgs/msg/Odometry", [odometry(j) for j in range(31)]),
    ("/tf", "tf2_msgs/msg/TFMessage", [tf(j) for j in range(31)]),
    ("/fix", "sensor_msgs/msg/NavSatFix", [navsatfix(j) for j in range(7)]),
    ("/imu", "sensor_msgs/msg/Imu", [imu(j) for j in range(61)]),
    ("/pose_be", "geometry_msgs/msg/PoseStamped", [pose_big_endian(k) for k in range(3)]),
]


def main():
    os.makedirs(FOLDER, exist_ok=True)
    db3 = NAME + "_0.db3"
    path = os.path.join(FOLDER, db3)
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT "
               "NULL, serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)")
    db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
               "timestamp INTEGER NOT NULL, data BLOB NOT NULL)")
    for topic_id, (name, type_name, messages) in enumerate(TOPICS, start=1):
        db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", (topic_id, name, type_name))
        for ns, data in messages:
            db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                       (topic_id, ns, data))
    db.commit()
    db.execute("VACUUM")
    db.close()
    stamps = [ns for _, _, messages in TOPICS for ns, _ in messages]
    count = len(stamps)
    lines = ["rosbag2_bagfile_information:", "  version: 5", "  storage_identifier: sqlite3",
             "  duration:", "    nanoseconds: %d" % (max(stamps) - min(stamps)),
             "  starting_time:", "    nanoseconds_since_epoch: %d" % min(stamps),
             "  message_count: %d" % count, "  topics_with_message_count:"]
    for name, type_name, messages in TOPICS:
        lines += ["    - topic_metadata:", "        name: " + name, "        type: " + type_name,
                  "        serialization_format: cdr", '        offered_qos_profiles: ""',
                  "      message_count: %d" % len(messages)]
    lines += ['  compression_format: ""', '  compression_mode: ""', "  relative_file_paths:",
              "    - " + db3]
    with open(os.path.join(FOLDER, "metadata.yaml"), "w") as out:
        out.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
