#!/usr/bin/env python3
"""Independent reader check of a tracksim MCAP recording.

Reads the file with the Python `mcap` package and decodes every message using only the schemas in
the file: protobuf channels through `mcap-protobuf-support` (foxglove.SceneUpdate,
foxglove.FrameTransforms and the series: tracksim.Stations, tracksim.Hull, …, from the descriptors
in the file), JSON channels (`/result`) through a JSON decoder that also checks each message
against the required keys of its JSON schema. Then checks the topics, that the series are
protobuf, the log times, the metadata, the run status, and that each station's `statics_load_n`
is the same in every `/stations` message.

    python check_mcap.py RUN.mcap [--expect-status complete|interrupted] [--json]

Exit status 0 when every check holds; messages name the file, topic and what is wrong.
"""

import argparse
import json
import sys

from mcap.decoder import DecoderFactory as McapDecoderFactory
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

EXPECTED_TOPICS = {
    "/scene": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransforms",
    "/stations": "tracksim.Stations",
    "/hull": "tracksim.Hull",
    "/ground": "tracksim.Ground",
    "/result": "tracksim.Result",
}
# Topics that are protobuf series when present (the track, the pad and the soil only with them).
SERIES_TOPICS = {
    "/stations": "tracksim.Stations",
    "/hull": "tracksim.Hull",
    "/ground": "tracksim.Ground",
    "/track": "tracksim.Track",
    "/pad": "tracksim.Pad",
    "/soil/shoes": "tracksim.SoilShoes",
}


def check_required(value, schema, where):
    """The keys a JSON schema requires are present, recursively through objects and arrays."""
    kind = schema.get("type")
    if kind == "object":
        if not isinstance(value, dict):
            raise ValueError(f"{where}: expected an object, got {type(value).__name__}")
        for key in schema.get("required", []):
            if key not in value:
                raise ValueError(f"{where}: missing required key `{key}`")
        for key, sub in schema.get("properties", {}).items():
            if key in value:
                check_required(value[key], sub, f"{where}.{key}")
    elif kind == "array":
        if not isinstance(value, list):
            raise ValueError(f"{where}: expected an array")
        for i, item in enumerate(value):
            check_required(item, schema.get("items", {}), f"{where}[{i}]")
    elif kind == "number":
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise ValueError(f"{where}: expected a number, got {value!r}")


def plain(value):
    """A decoded protobuf field as plain JSON: repeated fields as lists."""
    return value if isinstance(value, (int, float, str)) else list(value)


class JsonDecoderFactory(McapDecoderFactory):
    """Decodes `json` messages with a `jsonschema` schema taken from the file."""

    def decoder_for(self, message_encoding, schema):
        if message_encoding != "json" or schema is None or schema.encoding != "jsonschema":
            return None
        json_schema = json.loads(schema.data)

        def decode(data):
            value = json.loads(data)
            check_required(value, json_schema, schema.name)
            return value

        return decode


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path")
    parser.add_argument("--expect-status", choices=["complete", "interrupted", "failed"])
    parser.add_argument("--expect-track", action="store_true",
                        help="the run had its track: require the /track series")
    parser.add_argument("--json", action="store_true", help="print the findings as JSON")
    args = parser.parse_args()
    path = args.path

    def fail(message):
        print(f"{path}: {message}", file=sys.stderr)
        sys.exit(1)

    counts = {}
    schemas = {}
    last_time = -1
    last = {}
    # Each station's statics load (None: absent), the same in every /stations message.
    statics = None
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoderFactory(), JsonDecoderFactory()])
        try:
            summary = reader.get_summary()
        except Exception as e:  # not an MCAP file, or a truncated one
            fail(f"not a readable MCAP file: {type(e).__name__}: {e}")
        if summary is None:
            fail("no summary section (the file was not finished)")
        for channel in summary.channels.values():
            if channel.schema_id == 0 or channel.schema_id not in summary.schemas:
                fail(f"channel {channel.topic} has no schema")
            if channel.topic in SERIES_TOPICS:
                schema = summary.schemas[channel.schema_id]
                expected = (SERIES_TOPICS[channel.topic], "protobuf", "protobuf")
                found = (schema.name, schema.encoding, channel.message_encoding)
                if found != expected:
                    fail(f"channel {channel.topic}: schema, encodings {found}, expected {expected}")
        try:
            for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
                if message.log_time < last_time:
                    fail(f"{channel.topic}: log time went back ({message.log_time} < {last_time})")
                last_time = message.log_time
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                schemas[channel.topic] = schema.name
                last[channel.topic] = decoded
                if channel.topic == "/stations":
                    # (Recordings before the field have none: None for every station.)
                    now = {s.label: (s.statics_load_n
                                     if "statics_load_n" in s.DESCRIPTOR.fields_by_name
                                     and s.HasField("statics_load_n") else None)
                           for s in decoded.stations}
                    if statics is None:
                        statics = now
                    elif now != statics:
                        fail(f"/stations at {message.log_time} ns: statics_load_n {now}, "
                             f"earlier {statics}: not the same in every message")
        except Exception as e:  # a message the schemas cannot decode
            fail(f"decoding failed: {type(e).__name__}: {e}")
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}

    for topic, schema_name in EXPECTED_TOPICS.items():
        if topic not in counts:
            fail(f"topic {topic} missing (topics: {sorted(counts)})")
        if schemas[topic] != schema_name:
            fail(f"topic {topic}: schema {schemas[topic]}, expected {schema_name}")
    if args.expect_track and "/track" not in counts:
        fail(f"topic /track missing (topics: {sorted(counts)})")
    for name in ["scene", "solver", "tracksim", "result"]:
        if name not in metadata:
            fail(f"metadata record `{name}` missing (records: {sorted(metadata)})")
    if not metadata["scene"].get("text"):
        fail("metadata `scene` has no scene text")

    # The protobuf messages decoded into real objects with the fields the 3D panel needs.
    scene_update = last["/scene"]
    if not scene_update.entities or not all(e.frame_locked for e in scene_update.entities):
        fail("/scene: no entities, or an entity not frame-locked")
    frames = last["/tf"]
    parents = {t.child_frame_id: t.parent_frame_id for t in frames.transforms}
    if parents.get("hull") != "world":
        fail(f"/tf: hull's parent is {parents.get('hull')!r}, expected 'world'")
    entity_frames = {e.frame_id for e in scene_update.entities}
    missing = entity_frames - set(parents) - {"world"}
    if missing:
        fail(f"/scene: entities in frames without a transform: {sorted(missing)}")

    status = metadata["tracksim"].get("status")
    result = last["/result"]
    if result["status"] != status:
        fail(f"/result says {result['status']}, metadata says {status}")
    if args.expect_status and status != args.expect_status:
        fail(f"status {status}, expected {args.expect_status}")

    loads = {s.label: s.load_n for s in last["/stations"].stations}
    findings = {
        "file": path,
        "messages": counts,
        "status": status,
        "end_time_s": last_time * 1e-9,
        "final_loads_n": loads,
        "statics_loads_n": statics,
        "tracksim_version": metadata["tracksim"].get("tracksim_version"),
    }
    if "/track" in last:
        track = last["/track"]
        findings["final_track"] = {
            side: {k: plain(getattr(getattr(track, side), k))
                   for k in ("tension_n", "shoe_ground_force_n", "tensioner_force_n")}
            for side in ("left", "right")
        }
    if args.json:
        print(json.dumps(findings, indent=1))
    else:
        total = sum(counts.values())
        print(
            f"{path}: ok: {total} messages on {len(counts)} topics decoded from the file's own "
            f"schemas, status {status}, {last_time * 1e-9:.3f} s, "
            f"sum of final loads {sum(loads.values()):.1f} N"
        )


if __name__ == "__main__":
    main()
