#!/usr/bin/env python3
"""The Rerun blueprint of a tracksim recording, and a screenshot of it in Rerun's own viewer.

Converts RUN.mcap with Rerun's MCAP importer (application id `tracksim`, simulated time as the
`message_log_time` duration timeline), writes the blueprint (`docs/rerun-blueprint.rbl` by
default): the 3D view of the bodies (`/bodies/**` point clouds moved by `/tf`) beside time
series of the wheel loads against the statics (per side, over the last 10 s: each station's
`.stations[i].load_n` as a thin line and its `.stations[i].statics_load_n` as a thicker, opaque
flat line of the same colour), the hull pitch, the track's tensioner forces and top-strand tension (`/track`) and, with an instrumented
pad, its pressure (`/pad` `.pressure_pa`). The series are plotted straight from the protobuf
struct columns through component mappings with selectors: nothing is added to the recording.
Then it opens both in a headless Rerun viewer (Vulkan through Mesa's lavapipe: `apt-get install
mesa-vulkan-drivers`), moves the time cursor to the end and saves a screenshot.

    tests/python/run.sh ...                       # once: the venv with rerun-sdk (pinned)
    target/py-venv/bin/python docs/tools/rerun-screenshot/screenshot.py RUN.mcap \\
        [--blueprint docs/rerun-blueprint.rbl] [--png docs/img/rerun-blueprint.png]

To look at a recording with the blueprint yourself:

    rerun mcap convert RUN.mcap -o RUN.rrd --application-id tracksim --timeline-type duration
    rerun RUN.rrd docs/rerun-blueprint.rbl
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import rerun as rr
import rerun.blueprint as rrb
from rerun.blueprint.encodings import ComponentSourceKind, VisualizerComponentMapping

APP_ID = "tracksim"
TIMELINE = "message_log_time"


# One colour per station along a side (matplotlib's first six), the same in the Foxglove layout.
PALETTE = [0x1F77B4, 0xFF7F0E, 0x2CA02C, 0xD62728, 0x9467BD, 0x8C564B]


def series(entity, schema, selector, name, color=None, width=None):
    """A time-series line set of `selector` on the protobuf struct column of `entity`."""
    mapping = VisualizerComponentMapping(
        target="Scalars:scalars",
        source_kind=ComponentSourceKind.SourceComponent,
        source_component=f"{schema}:message",
        selector=selector,
    )
    return rr.SeriesLines(names=name, colors=color, widths=width).visualizer(mappings=[mapping])


def loads_view(side, stations, end_s, window_s=10.0):
    """One side's wheel loads against the statics over the last `window_s` of the run, as in the
    Foxglove layout: per station (`stations`: its index in the message and its label) the
    simulated load, thin and translucent, and over it the statics' load (`statics_load_n`, the
    same in every message: a flat line), opaque and thicker, in the same colour (Rerun draws no
    dashes). The y axis from 30 to 60 kN: the drive-over's loads, without the drop's spikes."""
    loads, statics = [], []
    for k, (i, label) in enumerate(stations):
        rgb = PALETTE[k % len(PALETTE)]
        loads.append(series("/stations", "tracksim.Stations", f".stations[{i}].load_n", label,
                            color=(rgb << 8) | 0x90, width=1.0))
        statics.append(series("/stations", "tracksim.Stations", f".stations[{i}].statics_load_n",
                              f"{label} statics", color=(rgb << 8) | 0xFF, width=2.5))
    last = rrb.TimeAxis(view_range=rr.TimeRange(
        start=rr.TimeRangeBoundary.absolute(seconds=max(0.0, end_s - window_s)),
        end=rr.TimeRangeBoundary.absolute(seconds=end_s)))
    return rrb.TimeSeriesView(
        axis_x=last, axis_y=rrb.ScalarAxis(range=(30e3, 60e3)),
        name=f"{side} wheel loads (N), last {window_s:g} s, against the statics (flat lines)",
        contents="/stations", overrides={"/stations": loads + statics})


def blueprint(stations, with_pad, with_track, hull, end_s):
    """The layout; `stations`: (side, label) of each station in the `/stations` message's order.
    The 3D eye looks at `hull` (its position at the end) from the front left; the plots show the
    whole run, 0 to `end_s`."""
    whole = rrb.TimeAxis(view_range=rr.TimeRange(start=rr.TimeRangeBoundary.absolute(seconds=0.0),
                                                 end=rr.TimeRangeBoundary.absolute(seconds=end_s)))
    plots = [
        loads_view(side.capitalize(),
                   [(i, label) for i, (s, label) in enumerate(stations) if s == side], end_s)
        for side in ("left", "right")
    ]
    plots += [
        rrb.TimeSeriesView(
            axis_x=whole,
            name="Hull pitch (deg, + nose down)", contents="/hull",
            overrides={"/hull": [series("/hull", "tracksim.Hull", ".pitch_deg", "pitch_deg")]}),
    ]
    if with_track:
        plots.append(rrb.TimeSeriesView(
            axis_x=whole,
            name="Track tension (N)", contents="/track",
            overrides={"/track": [
                series("/track", "tracksim.Track", ".left.tensioner_force_n", "left tensioner"),
                series("/track", "tracksim.Track", ".right.tensioner_force_n", "right tensioner"),
                series("/track", "tracksim.Track", ".left.idler_balance_tension_n",
                       "left top strand"),
            ]}))
    if with_pad:
        plots.append(rrb.TimeSeriesView(
            axis_x=whole,
            name="Pad pressure (Pa)", contents="/pad",
            overrides={"/pad": [series("/pad", "tracksim.Pad", ".pressure_pa", "pressure_pa")]}))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(
                name="3D", origin="/", contents=["/bodies/**", "/tf"],
                eye_controls=rrb.EyeControls3D(
                    position=(hull[0] + 5.0, hull[1] + 6.0, hull[2] + 3.0),
                    look_target=(hull[0], hull[1], hull[2] - 0.3))),
            # The two wheel-load plots taller than the others.
            rrb.Vertical(*plots, row_shares=[3, 3] + [2] * (len(plots) - 2)),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(state="collapsed"),
        collapse_panels=True,
    )


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    docs = os.path.dirname(os.path.dirname(here))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mcap")
    parser.add_argument("--blueprint", default=os.path.join(docs, "rerun-blueprint.rbl"))
    parser.add_argument("--png", default=os.path.join(docs, "img", "rerun-blueprint.png"))
    parser.add_argument("--settle", type=float, default=8.0,
                        help="seconds to let the viewer load before the screenshot")
    args = parser.parse_args()

    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory
    with open(args.mcap, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        hull = (0.0, 0.0, 0.0)
        stations = []
        for _, _, _, msg in reader.iter_decoded_messages(topics=["/stations"]):
            stations = [(s.side, s.label) for s in msg.stations]
            break
        for _, _, _, tf in reader.iter_decoded_messages(topics=["/tf"]):
            for t in tf.transforms:
                if t.child_frame_id == "hull":
                    hull = (t.translation.x, t.translation.y, t.translation.z)
    topics = {c.topic for c in summary.channels.values()}
    end_ns = summary.statistics.message_end_time

    bp = blueprint(stations, with_pad="/pad" in topics, with_track="/track" in topics, hull=hull,
                   end_s=end_ns * 1e-9)
    bp.save(APP_ID, args.blueprint)

    tmp = tempfile.TemporaryDirectory()
    rrd = os.path.join(tmp.name, "run.rrd")
    rerun_cli = os.path.join(os.path.dirname(sys.executable), "rerun")
    subprocess.run([rerun_cli, "mcap", "convert", args.mcap, "-o", rrd, "--application-id",
                    APP_ID, "--timeline-type", "duration"], check=True, capture_output=True)

    # The viewer is the venv's `rerun` too: spawn looks for it on PATH, which a venv python run
    # by its path (as above) does not have.
    os.environ["PATH"] = os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", "")
    viewer = rr.Viewer.spawn(headless=True, hide_welcome_screen=True, port=9877)
    try:
        # The blueprint first, in the background; then the recording, shown (the active one).
        viewer.open(args.blueprint, navigate=False)
        opened = viewer.open(rrd)
        deadline = time.monotonic() + 120
        while viewer.get_state().loading and time.monotonic() < deadline:
            time.sleep(0.5)
        time.sleep(args.settle)
        viewer.set_time(TIMELINE, duration=end_ns * 1e-9, play_state="paused",
                        recording=opened.store_ids[0] if opened.store_ids else None)
        time.sleep(2.0)
        viewer.save_screenshot(args.png)
    finally:
        viewer.quit()
    print(f"wrote {args.blueprint} and {args.png}")


if __name__ == "__main__":
    main()
