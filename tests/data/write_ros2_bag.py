"""Writes a small ROS 2 bag (a folder: metadata.yaml and MCAP storage)
with the MCAP project's own Python writer and CDR laid out here by hand,
for `cowcatcher replay`'s tests: a robot driving along x at 1 m/s for one
second, posed by /tf (odom -> base_link at 50 Hz), its laser on /tf_static
0.2 m ahead and 0.5 m up, pitched 10 degrees down; 37 LaserScan messages
(37.5 a second, as an LMS 200 sends) of 181 beams over 180 degrees, each range where the beam meets a flat
floor (z = 0), +inf where that is beyond range_max (8 m).

With --wide, the laser is a 270-degree one of 1081 beams (0.25 degrees
apart), as many lidars other than the LMS 200 are.

usage: write_ros2_bag.py OUT_FOLDER [--second-scan-topic] [--wide]
"""

import math
import os
import struct
import sys

from mcap.writer import Writer

PITCH = math.radians(10.0)
SCANS = 37
LASER = (0.2, 0.0, 0.5)


class Cdr:
    """XCDR1 little-endian: alignment counted from after the 4-byte header."""

    def __init__(self):
        self.b = bytearray()

    def align(self, n):
        while len(self.b) % n:
            self.b.append(0)

    def pack(self, fmt, size, *values):
        self.align(size)
        self.b += struct.pack("<" + fmt, *values)

    def string(self, s):
        data = s.encode() + b"\0"
        self.pack("I", 4, len(data))
        self.b += data

    def header(self, t, frame):
        sec = int(t)
        self.pack("i", 4, sec)
        self.pack("I", 4, round((t - sec) * 1e9))
        self.string(frame)

    def bytes(self):
        return b"\x00\x01\x00\x00" + bytes(self.b)


WIDE = "--wide" in sys.argv


def laser_scan(t):
    c = Cdr()
    c.header(t, "laser")
    n, field = (1081, 1.5 * math.pi) if WIDE else (181, math.pi)
    step = field / (n - 1)
    for v in (-field / 2, field / 2, step, 0.0, 0.0266, 0.05, 8.0):
        c.pack("f", 4, v)
    c.pack("I", 4, n)
    for i in range(n):
        phi = -field / 2 + i * step
        down = math.sin(PITCH) * math.cos(phi)
        r = LASER[2] / down if down > 1e-9 else math.inf
        c.pack("f", 4, r if r <= 8.0 else math.inf)
    c.pack("I", 4, 0)
    return c.bytes()


def transform(c, t, parent, child, xyz, quat):
    c.header(t, parent)
    c.string(child)
    for v in xyz:
        c.pack("d", 8, v)
    for v in quat:
        c.pack("d", 8, v)


def tf_message(transforms):
    c = Cdr()
    c.pack("I", 4, len(transforms))
    for args in transforms:
        transform(c, *args)
    return c.bytes()


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    mcap_name = "drive_0.mcap"
    count = {"/scan": 0, "/tf": 0, "/tf_static": 0, "/scan_rear": 0}
    with open(os.path.join(out, mcap_name), "wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="cowcatcher tests")

        def channel(topic, schema):
            sid = w.register_schema(name=schema, encoding="ros2msg", data=b"")
            return w.register_channel(topic=topic, message_encoding="cdr", schema_id=sid)

        scan = channel("/scan", "sensor_msgs/msg/LaserScan")
        tf = channel("/tf", "tf2_msgs/msg/TFMessage")
        tf_static = channel("/tf_static", "tf2_msgs/msg/TFMessage")
        rear = None
        if "--second-scan-topic" in sys.argv:
            rear = channel("/scan_rear", "sensor_msgs/msg/LaserScan")

        def add(cid, topic, t, data):
            ns = round(t * 1e9)
            w.add_message(channel_id=cid, log_time=ns, publish_time=ns, data=data)
            count[topic] += 1

        half = PITCH / 2
        pitched = (0.0, math.sin(half), 0.0, math.cos(half))
        add(tf_static, "/tf_static", 0.0,
            tf_message([(0.0, "base_link", "laser", LASER, pitched)]))
        for k in range(51):
            t = k * 0.02
            add(tf, "/tf", t,
                tf_message([(t, "odom", "base_link", (t, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))]))
        for k in range(SCANS):
            t = 0.01 + k * 0.0266
            add(scan, "/scan", t, laser_scan(t))
            if rear is not None:
                add(rear, "/scan_rear", t, laser_scan(t))
        w.finish()
    topics = "".join(
        f"    - topic_metadata:\n        name: {name}\n        type: {kind}\n"
        f"        serialization_format: cdr\n      message_count: {count[name]}\n"
        for name, kind in [("/scan", "sensor_msgs/msg/LaserScan"),
                           ("/tf", "tf2_msgs/msg/TFMessage"),
                           ("/tf_static", "tf2_msgs/msg/TFMessage")]
    )
    with open(os.path.join(out, "metadata.yaml"), "w") as f:
        f.write(
            "rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n"
            f"  relative_file_paths:\n    - {mcap_name}\n"
            "  duration:\n    nanoseconds: 1000000000\n"
            "  starting_time:\n    nanoseconds_since_epoch: 0\n"
            f"  message_count: {sum(count.values())}\n"
            f"  topics_with_message_counts:\n{topics}"
        )


main()
