//! A recording of the paper scene read back with the `mcap` crate.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use foxglove::Decode;
use foxglove::messages::{FrameTransforms, PointCloud, SceneUpdate};
use tracksim_record::messages::{GroundMsg, HullMsg, ResultMsg, Series, StationsMsg};
use tracksim_record::points::TOPIC_BODIES_PREFIX;
use tracksim_record::{RecordError, Recorder, RecorderOptions};
use tracksim_sim::{SimOptions, Simulation};

const TOPICS: [&str; 6] = ["/scene", "/tf", "/stations", "/hull", "/ground", "/result"];

/// A series message, decoded with its `prost` mirror, from a channel with its protobuf schema.
fn series<T: Series>(msg: &mcap::Message) -> T {
    let schema = msg.channel.schema.as_ref().unwrap();
    assert_eq!(
        (schema.name.as_str(), schema.encoding.as_str()),
        (T::SCHEMA_NAME, "protobuf"),
        "{}",
        msg.channel.topic
    );
    prost::Message::decode(&msg.data[..]).unwrap()
}

fn metadata(bytes: &[u8]) -> BTreeMap<String, BTreeMap<String, String>> {
    let summary = mcap::Summary::read(bytes)
        .unwrap()
        .expect("a summary section");
    summary
        .metadata_indexes
        .iter()
        .map(|ix| {
            let m = mcap::read::metadata(bytes, ix).unwrap();
            (m.name, m.metadata)
        })
        .collect()
}

#[test]
fn settled_recording_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::paper_scene();
    let (path, report, sim) = common::record_settle(&scene, &dir.path().join("paper.mcap"));
    // The replay is the reference run.
    for (s, r) in sim.station_states().iter().zip(&report.stations) {
        assert_eq!(
            s.load_n, r.load_n,
            "{}: replay differs from settle()",
            s.label
        );
    }
    // Only the final file is left.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["paper.mcap"]);

    let bytes = std::fs::read(&path).unwrap();
    let mut topics = BTreeSet::new();
    let mut last_time = 0;
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    let mut last_stations = None;
    let mut last_hull = None;
    let mut last_ground = None;
    let mut result = None;
    let mut scene_update = None;
    let mut last_tf = None;
    let mut bodies = BTreeSet::new();
    for msg in mcap::MessageStream::new(&bytes).unwrap() {
        let msg = msg.unwrap();
        let ch = &msg.channel;
        let schema = ch
            .schema
            .as_ref()
            .unwrap_or_else(|| panic!("{} has no schema", ch.topic));
        assert!(!schema.data.is_empty(), "{}: empty schema", ch.topic);
        match schema.encoding.as_str() {
            "protobuf" => assert_eq!(ch.message_encoding, "protobuf", "{}", ch.topic),
            "jsonschema" => {
                assert_eq!(ch.message_encoding, "json", "{}", ch.topic);
                serde_json::from_slice::<serde_json::Value>(&schema.data).unwrap();
            }
            other => panic!("{}: schema encoding {other}", ch.topic),
        }
        assert!(
            msg.log_time >= last_time,
            "{}: log time went back",
            ch.topic
        );
        last_time = msg.log_time;
        topics.insert(ch.topic.clone());
        *count.entry(ch.topic.clone()).or_default() += 1;
        match ch.topic.as_str() {
            "/stations" => {
                let m: StationsMsg = series(&msg);
                assert_eq!(msg.log_time, (m.time_s * 1e9).round() as u64);
                last_stations = Some(m);
            }
            "/hull" => last_hull = Some(series::<HullMsg>(&msg)),
            "/ground" => last_ground = Some(series::<GroundMsg>(&msg)),
            "/result" => result = Some(serde_json::from_slice::<ResultMsg>(&msg.data).unwrap()),
            "/scene" => {
                assert_eq!(schema.name, "foxglove.SceneUpdate");
                scene_update = Some(SceneUpdate::decode(&msg.data[..]).unwrap());
            }
            "/tf" => {
                assert_eq!(schema.name, "foxglove.FrameTransforms");
                last_tf = Some(FrameTransforms::decode(&msg.data[..]).unwrap());
            }
            t if t.starts_with(TOPIC_BODIES_PREFIX) => {
                assert_eq!(schema.name, "foxglove.PointCloud");
                let cloud = PointCloud::decode(&msg.data[..]).unwrap();
                let id = &t[TOPIC_BODIES_PREFIX.len()..];
                let frame = if id == "ground" { "world" } else { id };
                assert_eq!(cloud.frame_id, frame, "{t}");
                assert!(!cloud.data.is_empty(), "{t}: no points");
                bodies.insert(t.to_string());
            }
            t => panic!("unexpected topic {t}"),
        }
    }
    topics.retain(|t| !t.starts_with(TOPIC_BODIES_PREFIX));
    assert_eq!(topics, TOPICS.iter().map(|t| t.to_string()).collect());
    // One point cloud per `/scene` entity (the bodies and the ground), once.
    let entities = scene_update.as_ref().unwrap().entities.len();
    assert_eq!(bodies.len(), entities);
    assert!(bodies.iter().all(|t| count[t] == 1));
    // Series at every step (plus the start), 3D at 50 Hz, geometry and result once.
    // The settle's steps and the verification's after them.
    let steps = (report.steps + report.verification.as_ref().map_or(0, |v| v.steps)) as usize;
    assert_eq!(count["/stations"], steps + 1);
    assert_eq!(count["/hull"], steps + 1);
    assert_eq!(count["/scene"], 1);
    assert_eq!(count["/result"], 1);
    let frames = count["/tf"] as f64;
    let sim_s = report.settle_sim_s + report.verification.as_ref().map_or(0.0, |v| v.hold_s);
    let expected = sim_s * 50.0;
    assert!(
        (frames - expected).abs() <= 2.0,
        "{frames} frames for {expected}"
    );
    assert_eq!(last_time, (sim_s * 1e9).round() as u64);

    // Final loads and pose equal the settle report's.
    let st = last_stations.unwrap();
    assert_eq!(st.stations.len(), report.stations.len());
    for (m, r) in st.stations.iter().zip(&report.stations) {
        assert_eq!(m.label, r.label);
        assert!(
            (m.load_n - r.load_n).abs() <= 1e-9 * r.load_n,
            "{}",
            r.label
        );
        assert!((m.beta_deg - r.beta_deg).abs() <= 1e-12, "{}", r.label);
        assert!((m.spring_torque_nm - r.spring_torque_nm).abs() <= 1e-9 * r.spring_torque_nm.abs());
    }
    let hull = last_hull.unwrap();
    assert!((hull.pitch_deg - report.hull.pitch_deg).abs() < 1e-12);
    assert!((hull.clearance_m - report.hull.clearance_m).abs() < 1e-12);
    let ground = last_ground.unwrap();
    assert!((ground.ground_reaction_n - report.ground_reaction_n).abs() < 1e-6);
    assert!(ground.reaction_error_rel.abs() < 1e-3);

    // The result message carries the report.
    let result = result.unwrap();
    assert_eq!(result.status, "complete");
    assert_eq!(result.summary["steps"], report.steps);
    let q1 = result.summary["stations"][0]["load_n"].as_f64().unwrap();
    assert!((q1 - report.stations[0].load_n).abs() <= 1e-9 * q1);

    // Geometry: one frame-locked entity per body in its own frame, plus the ground in `world`.
    let su = scene_update.unwrap();
    let bodies: Vec<String> = sim.bodies().map(|b| b.name.to_string()).collect();
    assert_eq!(su.entities.len(), bodies.len() + 1);
    for e in &su.entities {
        assert!(e.frame_locked);
        if e.id == "ground" {
            assert_eq!(e.frame_id, "world");
        } else {
            assert_eq!(e.frame_id, e.id);
            assert!(bodies.contains(&e.id));
            assert!(!e.cubes.is_empty() || !e.cylinders.is_empty());
        }
    }
    // Poses: the tree world → hull → arm → wheel; composing it gives the world poses.
    let tf = last_tf.unwrap();
    assert_eq!(tf.transforms.len(), bodies.len());
    let parent: BTreeMap<_, _> = tf
        .transforms
        .iter()
        .map(|t| (t.child_frame_id.clone(), t.parent_frame_id.clone()))
        .collect();
    assert_eq!(parent["hull"], "world");
    assert_eq!(parent["arm_L1"], "hull");
    assert_eq!(parent["wheel_R7"], "arm_R7");
    let hull_tf = tf
        .transforms
        .iter()
        .find(|t| t.child_frame_id == "hull")
        .unwrap();
    let z = hull_tf.translation.as_ref().unwrap().z;
    assert!((z - report.hull.clearance_m).abs() < 1e-9, "hull z {z}");

    // Metadata.
    let md = metadata(&bytes);
    assert_eq!(md["scene"]["text"], scene.source.text);
    assert_eq!(md["scene"]["name"], "paper-7wheel-torsion");
    assert_eq!(md["solver"]["dt_s"], scene.solver.dt_s.to_string());
    assert_eq!(md["tracksim"]["status"], "complete");
    assert_eq!(
        md["tracksim"]["tracksim_version"],
        env!("CARGO_PKG_VERSION")
    );
    let summary: serde_json::Value = serde_json::from_str(&md["result"]["summary_json"]).unwrap();
    assert_eq!(summary["settled"], true);
    let s = tracksim_scene::load_str("recorded.toml", &md["scene"]["text"], None).unwrap();
    assert_eq!(s.vehicle.stations.len(), 14);

    // zstd chunks.
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(!summary.chunk_indexes.is_empty());
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd")
    );
}

#[test]
fn interrupted_recording_is_readable_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::paper_scene();
    let path = dir.path().join("cut.mcap");
    let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
    let mut rec = Recorder::create(&path, &scene, RecorderOptions::from_scene(&scene)).unwrap();
    for _ in 0..30 {
        sim.step().unwrap();
        rec.record(&sim).unwrap();
    }
    let out = rec.finish_interrupted(&serde_json::Value::Null).unwrap();
    assert_eq!(out, path);
    let bytes = std::fs::read(&path).unwrap();
    let md = metadata(&bytes);
    assert_eq!(md["tracksim"]["status"], "interrupted");
    assert_eq!(md["result"]["status"], "interrupted");
    assert!(md["result"]["reason"].contains("Ctrl-C"));
    let mut n = 0;
    let mut result = None;
    for msg in mcap::MessageStream::new(&bytes).unwrap() {
        let msg = msg.unwrap();
        n += usize::from(!msg.channel.topic.starts_with(TOPIC_BODIES_PREFIX));
        if msg.channel.topic == "/result" {
            result = Some(serde_json::from_slice::<ResultMsg>(&msg.data).unwrap());
        }
    }
    assert_eq!(
        n,
        30 * 3 + 1 + 13 + 1,
        "series, scene, frames at 50 Hz, result"
    );
    let result = result.unwrap();
    assert_eq!(result.status, "interrupted");
    assert!((result.time_s - 30.0 * scene.solver.dt_s).abs() < 1e-9);
}

#[test]
fn a_dropped_recorder_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::paper_scene();
    let path = dir.path().join("never.mcap");
    let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
    let mut rec = Recorder::create(&path, &scene, RecorderOptions::from_scene(&scene)).unwrap();
    let temp = rec.temp_path().to_path_buf();
    assert!(temp.exists());
    sim.step().unwrap();
    rec.record(&sim).unwrap();
    drop(rec);
    assert!(!temp.exists() && !path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn time_must_not_go_back_and_bad_rates_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::paper_scene();
    let path = dir.path().join("t.mcap");
    let mut a = Simulation::new(&scene, &SimOptions::default()).unwrap();
    let b = Simulation::new(&scene, &SimOptions::default()).unwrap();
    let mut rec = Recorder::create(&path, &scene, RecorderOptions::default()).unwrap();
    a.step().unwrap();
    rec.record(&a).unwrap();
    let err = rec.record(&b).unwrap_err();
    assert!(matches!(err, RecordError::TimeWentBack { .. }), "{err}");
    assert!(err.to_string().contains("t.mcap"), "{err}");

    let bad = RecorderOptions {
        rate_hz: 0.0,
        ..RecorderOptions::default()
    };
    let err = Recorder::create(dir.path().join("bad.mcap"), &scene, bad)
        .err()
        .unwrap();
    assert!(err.to_string().contains("bad.mcap") && err.to_string().contains("3D record rate"));
    let err = Recorder::create(
        dir.path().join("no/such/dir/x.mcap"),
        &scene,
        RecorderOptions::default(),
    )
    .err()
    .unwrap();
    assert!(err.to_string().contains("x.mcap"), "{err}");
}

#[test]
fn decimated_series() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::paper_scene();
    let path = dir.path().join("d.mcap");
    let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
    let opts = RecorderOptions {
        rate_hz: 10.0,
        series_rate_hz: Some(30.0),
        ..RecorderOptions::default()
    };
    let mut rec = Recorder::create(&path, &scene, opts).unwrap();
    rec.record(&sim).unwrap();
    for _ in 0..120 {
        sim.step().unwrap();
        rec.record(&sim).unwrap();
    }
    rec.finish(&"ok").unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    for msg in mcap::MessageStream::new(&bytes).unwrap() {
        *count.entry(msg.unwrap().channel.topic.clone()).or_default() += 1;
    }
    // 1 s at 120 Hz steps: series at 30 Hz → t = 0, 1/30, …, 1 (31), 3D at 10 Hz → 11.
    assert_eq!(count["/stations"], 31);
    assert_eq!(count["/tf"], 11);
}

/// The caller's statics loads are in every station of every `/stations` message (the values
/// handed over: the recorder only copies them), absent past the end of the list given and in a
/// recording without them; setting them after the first record is refused.
#[test]
fn statics_loads_are_in_every_stations_message() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::paper_scene();
    let n = scene.vehicle.stations.len();
    // One short of the stations: the last one has none.
    let loads: Vec<f64> = (0..n - 1).map(|i| 1000.0 + i as f64).collect();
    for given in [Some(loads.clone()), None] {
        let path = dir.path().join("s.mcap");
        let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
        let mut rec = Recorder::create(&path, &scene, RecorderOptions::from_scene(&scene)).unwrap();
        if let Some(l) = &given {
            rec.set_statics_loads(l.clone()).unwrap();
        }
        rec.record(&sim).unwrap();
        for _ in 0..10 {
            sim.step().unwrap();
            rec.record(&sim).unwrap();
        }
        let err = rec.set_statics_loads(loads.clone()).unwrap_err();
        assert!(err.to_string().contains("before the first record"), "{err}");
        rec.finish(&"ok").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let mut messages = 0;
        for msg in mcap::MessageStream::new(&bytes).unwrap() {
            let msg = msg.unwrap();
            if msg.channel.topic != "/stations" {
                continue;
            }
            messages += 1;
            let m: StationsMsg = series(&msg);
            assert_eq!(m.stations.len(), n);
            for (i, s) in m.stations.iter().enumerate() {
                let want = given.as_ref().and_then(|l| l.get(i).copied());
                assert_eq!(s.statics_load_n, want, "{} at {} s", s.label, m.time_s);
            }
        }
        assert_eq!(messages, 11);
    }
}
