"""Copies an MCAP file keeping only its Foxglove channels (`/scan`, `/tf`,
`/points`, `/map`, `/world`), as a recording from another tool would look,
with the MCAP project's own Python reader and writer.

usage: strip_to_foxglove.py IN.mcap OUT.mcap
"""

import sys

from mcap.reader import make_reader
from mcap.writer import Writer

KEEP = {"/scan", "/tf", "/points", "/map", "/world"}

with open(sys.argv[1], "rb") as src, open(sys.argv[2], "wb") as dst:
    writer = Writer(dst)
    writer.start(profile="", library="another tool")
    schemas, channels = {}, {}
    for schema, channel, message in make_reader(src).iter_messages():
        if channel.topic not in KEEP:
            continue
        if schema.id not in schemas:
            schemas[schema.id] = writer.register_schema(
                name=schema.name, encoding=schema.encoding, data=schema.data
            )
        if channel.id not in channels:
            channels[channel.id] = writer.register_channel(
                topic=channel.topic,
                message_encoding=channel.message_encoding,
                schema_id=schemas[schema.id],
            )
        writer.add_message(
            channel_id=channels[channel.id],
            log_time=message.log_time,
            publish_time=message.publish_time,
            data=message.data,
        )
    writer.finish()
