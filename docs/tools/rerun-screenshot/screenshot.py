#!/usr/bin/env python3
"""The Rerun blueprint of a tracksim recording, and a screenshot of it in Rerun's own viewer.

Converts RUN.mcap with Rerun's MCAP importer (application id `tracksim`, simulated time as the
`message_log_time` duration timeline), writes the blueprint (`docs/rerun-blueprint.rbl` by
default): the 3D view of the bodies (`/bodies/**` point clouds moved by `/tf`) beside time
series of the wheel loads (`/stations` `.stations[].load_n`, one line per station), the hull
pitch, the track's tensioner forces and top-strand tension (`/track`) and, with an instrumented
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


def series(entity, schema, selector, name):
    """A time-series line set of `selector` on the protobuf struct column of `entity`."""
    mapping = VisualizerComponentMapping(
        target="Scalars:scalars",
        source_kind=ComponentSourceKind.SourceComponent,
        source_component=f"{schema}:message",
        selector=selector,
    )
    return rr.SeriesLines(names=name).visualizer(mappings=[mapping])


def blueprint(with_pad, with_track, hull, end_s):
    """The layout; the 3D eye looks at `hull` (its position at the end) from the front left; the
    plots show the whole run, 0 to `end_s`."""
    whole = rrb.TimeAxis(view_range=rr.TimeRange(start=rr.TimeRangeBoundary.absolute(seconds=0.0),
                                                 end=rr.TimeRangeBoundary.absolute(seconds=end_s)))
    plots = [
        rrb.TimeSeriesView(
            axis_x=whole,
            name="Wheel loads (N)", contents="/stations",
            overrides={"/stations": [series("/stations", "tracksim.Stations",
                                            ".stations[].load_n", "load_n")]}),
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
            rrb.Vertical(*plots),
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
        for _, _, _, tf in reader.iter_decoded_messages(topics=["/tf"]):
            for t in tf.transforms:
                if t.child_frame_id == "hull":
                    hull = (t.translation.x, t.translation.y, t.translation.z)
    topics = {c.topic for c in summary.channels.values()}
    end_ns = summary.statistics.message_end_time

    bp = blueprint(with_pad="/pad" in topics, with_track="/track" in topics, hull=hull,
                   end_s=end_ns * 1e-9)
    bp.save(APP_ID, args.blueprint)

    tmp = tempfile.TemporaryDirectory()
    rrd = os.path.join(tmp.name, "run.rrd")
    rerun_cli = os.path.join(os.path.dirname(sys.executable), "rerun")
    subprocess.run([rerun_cli, "mcap", "convert", args.mcap, "-o", rrd, "--application-id",
                    APP_ID, "--timeline-type", "duration"], check=True, capture_output=True)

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
