"""Reads a cowcatcher recording with the public Python MCAP reader and
Foxglove's protobuf support, none of the project's code, and checks what
Foxglove expects of it. Prints a JSON summary for the Rust test to compare.

Usage: python3 independent_reader.py RECORDING.mcap
"""

import json
import math
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

FOXGLOVE = {
    "/scan": "foxglove.LaserScan",
    "/tf": "foxglove.FrameTransforms",
    "/points": "foxglove.PointCloud",
    "/map": "foxglove.Grid",
    "/world": "foxglove.SceneUpdate",
}
NUMERIC_SIZE = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 8: 8}


def fail(message):
    print(message, file=sys.stderr)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def check_grid(grid):
    check(grid.frame_id == "world", f"grid frame {grid.frame_id}")
    check(grid.cell_stride > 0 and grid.column_count > 0, "grid strides")
    check(grid.row_stride == grid.column_count * grid.cell_stride, "row_stride = columns x cell_stride")
    check(len(grid.data) % grid.row_stride == 0, "whole rows")
    for f in grid.fields:
        check(f.offset + NUMERIC_SIZE[f.type] <= grid.cell_stride, f"field {f.name} fits its cell")
    return {f.name: (f.offset, f.type) for f in grid.fields}, len(grid.data) // grid.row_stride


def main(path):
    counts = {}
    log_times = []
    fields = None
    rows = columns = 0
    with open(path, "rb") as f:
        reader = make_reader(f)
        factory = DecoderFactory()
        decoders = {}
        summary = reader.get_summary()
        check(summary is not None, "the file has a summary")
        check(len(summary.chunk_indexes) > 0, "the file has chunk indexes")
        check(all(c.compression == "zstd" for c in summary.chunk_indexes), "zstd chunks")
        schemas = {}
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            schemas[channel.topic] = [schema.name, schema.encoding, channel.message_encoding]
        for topic, name in FOXGLOVE.items():
            if topic in schemas:
                check(schemas[topic] == [name, "protobuf", "protobuf"], f"{topic}: {schemas[topic]}")
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            decoded = None
            if channel.message_encoding == "protobuf":
                if channel.id not in decoders:
                    decoders[channel.id] = factory.decoder_for("protobuf", schema)
                decoded = decoders[channel.id](message.data)
            log_times.append(message.log_time)
            if channel.topic == "/scan":
                check(decoded.frame_id == "laser", "scan frame")
                check(abs(decoded.start_angle + math.pi / 2) < 1e-9, f"start_angle {decoded.start_angle}")
                check(abs(decoded.end_angle - math.pi / 2) < 1e-9, f"end_angle {decoded.end_angle}")
                check(len(decoded.ranges) == 361, "361 ranges")
            elif channel.topic == "/tf":
                names = [(t.parent_frame_id, t.child_frame_id) for t in decoded.transforms]
                check(names == [("world", "base_link"), ("base_link", "laser")], f"tf {names}")
            elif channel.topic == "/points":
                check(decoded.point_stride == 16, "point stride")
                check(len(decoded.data) % 16 == 0, "whole points")
            elif channel.topic == "/map":
                fields, rows = check_grid(decoded)
                columns = decoded.column_count
            elif channel.topic in ("/lms200/scan", "/truth"):
                json.loads(message.data)
        check(all(a <= b for a, b in zip(log_times, log_times[1:])), "log times in order")
        attachments = [a.name for a in reader.iter_attachments()]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    print(json.dumps({
        "schemas": schemas,
        "counts": counts,
        "statistics": {summary.channels[k].topic: v for k, v in summary.statistics.channel_message_counts.items()},
        "grid_fields": fields,
        "grid_rows": rows,
        "grid_columns": columns,
        "attachments": sorted(attachments),
        "metadata": metadata,
    }))


if __name__ == "__main__":
    main(sys.argv[1])
