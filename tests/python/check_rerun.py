#!/usr/bin/env python3
"""Rerun's own reader of a tracksim MCAP recording.

Converts the file with Rerun's MCAP importer (`rerun mcap convert RUN.mcap -o RUN.rrd
--timeline-type duration`, the `rerun-sdk` pinned in requirements.txt), reads the .rrd back with
`rerun.chunk.RrdReader` and checks, against the descriptors in the MCAP file:

- every series channel (protobuf `tracksim.*`) became the struct column `<schema>:message` on the
  entity named after the topic, one row per message, with every field of the descriptor; every
  numeric field (at any depth: `.stations[].load_n`, `.left.tension_n[]`) turns into a plottable
  `Scalars:scalars` column through a Rerun lens with that selector (what a time-series view's
  component mapping does), and every text field (`label`, `side`, …) is a string column;
- `/tf` became `Transform3D` rows (translation, quaternion, parent and child frame) for every
  frame of the `/scene` entities;
- every `/bodies/<id>` point cloud became `Points3D` positions in the entity's `CoordinateFrame`
  (the geometry Rerun draws, moved by `/tf`).

    python check_rerun.py RUN.mcap [--rrd OUT.rrd] [--json]

Exit status 0 when every check holds; messages name the file, topic and what is wrong.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

from google.protobuf import descriptor_pb2
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

import rerun as rr
from rerun.chunk import DeriveLens, RrdReader

NUMERIC = {
    descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE,
    descriptor_pb2.FieldDescriptorProto.TYPE_FLOAT,
    descriptor_pb2.FieldDescriptorProto.TYPE_INT32,
    descriptor_pb2.FieldDescriptorProto.TYPE_INT64,
    descriptor_pb2.FieldDescriptorProto.TYPE_UINT32,
    descriptor_pb2.FieldDescriptorProto.TYPE_UINT64,
}
REPEATED = descriptor_pb2.FieldDescriptorProto.LABEL_REPEATED
MESSAGE = descriptor_pb2.FieldDescriptorProto.TYPE_MESSAGE
STRING = descriptor_pb2.FieldDescriptorProto.TYPE_STRING


def leaves(message, prefix=""):
    """(selector, kind) of every leaf field of a DescriptorProto; nested types are looked up among
    the message's own nested types (the foxglove derive declares them there)."""
    nested = {n.name: n for n in message.nested_type}
    for field in message.field:
        path = prefix + "." + field.name + ("[]" if field.label == REPEATED else "")
        if field.type == MESSAGE:
            inner = nested[field.type_name.split(".")[-1]]
            # Nested types of the nested message are declared in it, or beside it.
            merged = descriptor_pb2.DescriptorProto()
            merged.CopyFrom(inner)
            for n in message.nested_type:
                if n.name not in {m.name for m in merged.nested_type}:
                    merged.nested_type.add().CopyFrom(n)
            yield from leaves(merged, path)
        elif field.type in NUMERIC:
            # A proto3 `optional` field (`statics_load_n`, `idler_balance_tension_n`) may be
            # absent from every message of a run.
            yield path, "optional number" if field.proto3_optional else "number"
        elif field.type == STRING:
            yield path, "text"
        else:
            yield path, descriptor_pb2.FieldDescriptorProto.Type.Name(field.type)


def read_mcap(path):
    """Per topic: schema name, encoding, descriptor set and message count; the /scene entities."""
    channels = {}
    scene = None
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[ProtobufDecoderFactory()])
        summary = reader.get_summary()
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            channels[channel.topic] = {
                "schema": schema.name,
                "encoding": schema.encoding,
                "data": schema.data,
                "count": summary.statistics.channel_message_counts.get(channel.id, 0),
            }
        for _, channel, _, decoded in reader.iter_decoded_messages(topics=["/scene"]):
            scene = decoded
    return channels, scene


def top_message(schema_name, data):
    fds = descriptor_pb2.FileDescriptorSet.FromString(data)
    package, name = schema_name.rsplit(".", 1)
    for file in fds.file:
        if file.package == package:
            for m in file.message_type:
                if m.name == name:
                    return m
    raise ValueError(f"{schema_name} is not in its own descriptor set")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path")
    parser.add_argument("--rrd", help="keep the converted recording here")
    parser.add_argument("--json", action="store_true", help="print the findings as JSON")
    args = parser.parse_args()
    path = args.path

    def fail(message):
        print(f"{path}: {message}", file=sys.stderr)
        sys.exit(1)

    channels, scene = read_mcap(path)
    series = {t: c for t, c in channels.items()
              if c["encoding"] == "protobuf" and c["schema"].startswith("tracksim.")}
    if "/stations" not in series:
        fail(f"no protobuf /stations series (channels: {sorted(channels)})")

    tmp = tempfile.TemporaryDirectory()
    rrd = args.rrd or os.path.join(tmp.name, "run.rrd")
    rerun_cli = os.path.join(os.path.dirname(sys.executable), "rerun")
    done = subprocess.run([rerun_cli, "mcap", "convert", path, "-o", rrd,
                           "--timeline-type", "duration"],
                          capture_output=True, text=True)
    if done.returncode != 0:
        fail(f"rerun mcap convert failed: {done.stderr[-2000:]}")

    # Every chunk of the converted recording, by entity.
    by_entity = {}
    for chunk in RrdReader(rrd).stream():
        by_entity.setdefault(str(chunk.entity_path), []).append(chunk)

    findings = {"file": path, "rrd_bytes": os.path.getsize(rrd), "series": {}}
    for topic, c in sorted(series.items()):
        column = f"{c['schema']}:message"
        chunks = [ch for ch in by_entity.get(topic, [])
                  if column in ch.to_record_batch().schema.names]
        if not chunks:
            fail(f"{topic}: no `{column}` column in the Rerun conversion "
                 f"(entities: {sorted(by_entity)})")
        rows = sum(ch.num_rows for ch in chunks)
        if rows != c["count"]:
            fail(f"{topic}: {rows} rows in Rerun, {c['count']} messages in the file")
        fields = list(leaves(top_message(c["schema"], c["data"])))
        first = chunks[0]
        struct_type = str(first.to_record_batch().schema.field(column).type)
        plotted = []
        for selector, kind in fields:
            name = selector.rsplit(".", 1)[-1].rstrip("[]")
            if f"{name}:" not in struct_type:
                fail(f"{topic}: field {selector} missing from {struct_type}")
            if kind == "text":
                if f"{name}: string" not in struct_type and f"{name}: non-null Utf8" not in struct_type:
                    fail(f"{topic}: text field {selector} is not a string column: {struct_type}")
                continue
            if kind not in ("number", "optional number"):
                fail(f"{topic}: field {selector} of protobuf type {kind}")
            lens = DeriveLens(column, output_entity="/__check").to_component(
                rr.Scalars.descriptor_scalars(), selector)
            out = [o for o in first.apply_lenses(lens)
                   if "Scalars:scalars" in o.to_record_batch().schema.names]
            if not out or out[0].num_rows != first.num_rows:
                fail(f"{topic}: {selector} does not turn into a Scalars column")
            values = out[0].to_record_batch().column("Scalars:scalars")
            value_type = str(values.type)
            if not any(t in value_type for t in ("double", "float", "int")):
                fail(f"{topic}: {selector} gives {value_type}, not numbers")
            if kind == "number" and all(v.as_py() in (None, []) for v in values):
                fail(f"{topic}: {selector} has no value in {first.num_rows} rows")
            plotted.append(selector)
        # The last message's values, as Rerun reads them (the last chunk's last row).
        last = {}
        for selector in plotted:
            lens = DeriveLens(column, output_entity="/__check").to_component(
                rr.Scalars.descriptor_scalars(), selector)
            for o in chunks[-1].apply_lenses(lens):
                batch = o.to_record_batch()
                if "Scalars:scalars" in batch.schema.names:
                    last[selector] = batch.column("Scalars:scalars")[-1].as_py()
        findings["series"][topic] = {"rows": rows, "scalar_fields": plotted,
                                     "text_fields": [s for s, k in fields if k == "text"],
                                     "last": last}

    # Transforms: every /scene entity's frame is a child frame of a Transform3D on /tf.
    child_frames = set()
    for chunk in by_entity.get("/tf", []):
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if "Transform3D:child_frame" not in names:
            continue
        for needed in ("Transform3D:translation", "Transform3D:quaternion",
                       "Transform3D:parent_frame"):
            if needed not in names:
                fail(f"/tf: no {needed} column")
        for row in batch.column("Transform3D:child_frame").to_pylist():
            child_frames.update(row or [])
    body_frames = {e.frame_id for e in scene.entities} - {"world"}
    missing = body_frames - child_frames
    if missing:
        fail(f"/tf: no Rerun transform for {sorted(missing)[:10]} ({len(missing)} frames)")
    findings["transform_frames"] = len(child_frames)

    # Geometry: each entity's point cloud as Points3D in its frame.
    points = 0
    for e in scene.entities:
        topic = f"/bodies/{e.id}"
        if topic not in channels:
            fail(f"{topic}: no point cloud of entity {e.id} in the recording")
        found = None
        for chunk in by_entity.get(topic, []):
            batch = chunk.to_record_batch()
            if "Points3D:positions" in batch.schema.names:
                found = batch
        if found is None:
            fail(f"{topic}: no Points3D in the Rerun conversion")
        n = sum(len(r or []) for r in found.column("Points3D:positions").to_pylist())
        frames = {f for r in found.column("CoordinateFrame:frame").to_pylist() for f in (r or [])}
        if n == 0 or frames != {e.frame_id}:
            fail(f"{topic}: {n} points in frames {frames}, expected some in {e.frame_id!r}")
        points += n
    findings["bodies"] = len(scene.entities)
    findings["body_points"] = points

    if args.json:
        print(json.dumps(findings, indent=1))
    else:
        n = sum(len(s["scalar_fields"]) for s in findings["series"].values())
        print(f"{path}: ok in Rerun {rr.__version__}: {len(series)} series, {n} numeric fields "
              f"as Scalars, {len(child_frames)} transform frames, {len(scene.entities)} bodies "
              f"drawn with {points} points")


if __name__ == "__main__":
    main()
