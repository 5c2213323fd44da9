#!/usr/bin/env python3
"""Reads a ROS 2 bag with an independent reader (the `rosbags` package:
its own metadata.yaml, MCAP and CDR code) and prints what it holds as JSON.

Every message of every topic is decoded twice: with types built from the
bag's own `ros2msg` schemas alone, and, for the standard types, with the
reader's own definitions of ROS 2 Humble; the two must agree field for
field. Then the first and the last message of every topic are decoded
once more by the MCAP project's own ROS 2 decoder (`mcap-ros2-support`,
the schema parser of Foxglove's tools), from the schemas alone (all of
them would take seconds a bag), and it counts every message. The script fails (exit 1, the reason on
stderr) when a message does not decode, two decodings disagree, or
metadata.yaml's counts are not the file's.

Usage: read_ros2_bag.py BAG_FOLDER
"""

import json
import math
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore


def plain(value):
    """A decoded message as plain data, NaN kept apart from numbers."""
    if hasattr(value, "__dataclass_fields__"):
        return {k: plain(getattr(value, k)) for k in value.__dataclass_fields__}
    if hasattr(value, "tobytes"):
        return (value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return "NaN"
    return value


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(1)


def stamp_s(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def main():
    folder = sys.argv[1]
    humble = get_typestore(Stores.ROS2_HUMBLE)
    own = get_typestore(Stores.EMPTY)
    out = {"topics": {}, "scans": [], "odom": [], "tf": [], "tf_static": []}
    with Reader(folder) as reader:
        for c in reader.connections:
            if c.msgdef is None or not c.msgdef.data:
                fail(f"{c.topic}: the bag carries no message definition")
            own.register(get_types_from_msg(c.msgdef.data, c.msgtype))
            out["topics"][c.topic] = {
                "type": c.msgtype,
                "metadata_count": c.msgcount,
                "count": 0,
                "qos": str(c.ext.offered_qos_profiles),
            }
        for c, t_ns, raw in reader.messages():
            msg = own.deserialize_cdr(raw, c.msgtype)
            if c.msgtype in humble.types:
                standard = humble.deserialize_cdr(raw, c.msgtype)
                if plain(standard) != plain(msg):
                    fail(f"{c.topic} at {t_ns} ns: the bag's schema and ROS 2's disagree")
            topic = out["topics"][c.topic]
            topic["count"] += 1
            summarise(out, c.topic, msg, t_ns)
    for name, topic in out["topics"].items():
        if topic["count"] != topic["metadata_count"]:
            fail(f"{name}: metadata.yaml says {topic['metadata_count']}, the file holds {topic['count']}")
    for name, count in decoded_by_mcap_ros2(listed_files(folder)).items():
        if count != out["topics"][name]["count"]:
            fail(f"{name}: the MCAP decoder read {count} messages, rosbags {out['topics'][name]['count']}")
    print(json.dumps(out))


def listed_files(folder):
    """The MCAP files metadata.yaml lists, read with the YAML parser rosbags
    itself depends on."""
    from pathlib import Path

    from ruamel.yaml import YAML

    info = YAML(typ="safe").load(Path(folder, "metadata.yaml"))["rosbag2_bagfile_information"]
    return [Path(folder, name) for name in info["relative_file_paths"]]


def decoded_by_mcap_ros2(paths):
    """The first and last message of each topic of the bag's files decoded
    by the MCAP project's ROS 2 decoder; how many messages per topic."""
    counts, firsts, lasts = {}, {}, {}
    for path in paths:
        with open(path, "rb") as f:
            for schema, channel, message in make_reader(f).iter_messages():
                topic = channel.topic
                counts[topic] = counts.get(topic, 0) + 1
                firsts.setdefault(topic, (schema, channel, message))
                lasts[topic] = message
    factory = DecoderFactory()
    for topic, (schema, channel, first) in firsts.items():
        decode = factory.decoder_for(channel.message_encoding, schema)
        for message in (first, lasts[topic]):
            if decode is None or decode(message.data) is None:
                fail(f"{topic}: the MCAP decoder cannot decode it")
    return counts


def transform(t):
    return {
        "parent": t.header.frame_id,
        "child": t.child_frame_id,
        "stamp_s": stamp_s(t.header),
        "translation": [t.transform.translation.x, t.transform.translation.y, t.transform.translation.z],
        "rotation": [t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w],
    }


def summarise(out, topic, msg, t_ns):
    if topic == "/scan":
        ranges = [float(r) for r in msg.ranges]
        out["scans"].append({
            "stamp_s": stamp_s(msg.header),
            "log_time_ns": t_ns,
            "frame": msg.header.frame_id,
            "angle_min": float(msg.angle_min),
            "angle_max": float(msg.angle_max),
            "angle_increment": float(msg.angle_increment),
            "range_max": float(msg.range_max),
            "beams": len(ranges),
            "finite": sum(1 for r in ranges if math.isfinite(r)),
            "inf": sum(1 for r in ranges if math.isinf(r)),
            "nan": sum(1 for r in ranges if math.isnan(r)),
        })
    elif topic == "/odom":
        p = msg.pose.pose.position
        out["odom"].append({"stamp_s": stamp_s(msg.header), "frame": msg.header.frame_id,
                            "child": msg.child_frame_id, "x": p.x, "y": p.y})
    elif topic in ("/tf", "/tf_static"):
        out[topic.strip("/")].extend(transform(t) for t in msg.transforms)
    elif topic == "/points":
        fields = [(f.name, f.offset, f.datatype) for f in msg.fields]
        if fields != [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("range", 12, 7)]:
            fail(f"/points: fields {fields}")
        if len(msg.data) != msg.width * msg.point_step:
            fail(f"/points: {len(msg.data)} bytes for {msg.width} points")
        out.setdefault("points", 0)
        out["points"] += msg.width
    elif topic == "/map":
        data = msg.data.tolist()
        out["map"] = {
            "frame": msg.header.frame_id,
            "width": msg.info.width, "height": msg.info.height,
            "resolution": float(msg.info.resolution),
            "origin": [msg.info.origin.position.x, msg.info.origin.position.y],
            "occupied": data.count(100), "free": data.count(0), "unknown": data.count(-1),
            "data": data,
        }
    elif topic == "/elevation":
        layers = list(msg.layers)
        dims = [[(d.label, d.size, d.stride) for d in a.layout.dim] for a in msg.data]
        out["elevation"] = {
            "frame": msg.header.frame_id,
            "layers": layers,
            "basic_layers": list(msg.basic_layers),
            "resolution": msg.info.resolution,
            "length": [msg.info.length_x, msg.info.length_y],
            "centre": [msg.info.pose.position.x, msg.info.pose.position.y],
            "dims": dims,
            "class": [float(v) for v in msg.data[layers.index("class")].data],
            "elevation_finite": sum(1 for v in msg.data[layers.index("elevation")].data if math.isfinite(v)),
        }


if __name__ == "__main__":
    main()
