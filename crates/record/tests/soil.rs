//! A recording of the paper vehicle on bare wheels on a soil patch: the sinkage map
//! (`foxglove.Grid`) and the per-wheel soil series, read back with the `mcap` crate.

mod common;

use foxglove::Decode;
use foxglove::messages::Grid;
use tracksim_record::soil::{SOIL_RATE_HZ, SoilShoesMsg, TOPIC_SOIL_GRID, TOPIC_SOIL_SHOES};
use tracksim_record::{Recorder, RecorderOptions};
use tracksim_scene::SoilPatch;
use tracksim_scene::soil::named_soil;
use tracksim_sim::{SimOptions, Simulation};

#[test]
fn soil_recording_has_the_sinkage_map_and_per_wheel_pressure() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = common::paper_scene();
    scene.terrain.soil_patches = vec![SoilPatch {
        soil: named_soil("sandy_loam_lll_15").unwrap(),
        x_min_m: -5.0,
        x_max_m: 5.0,
        y_min_m: -2.5,
        y_max_m: 2.5,
        node_spacing_m: 0.05,
    }];
    let path = dir.path().join("soil.mcap");
    let mut sim = Simulation::new(&scene, &SimOptions::default()).unwrap();
    let mut rec = Recorder::create(&path, &scene, RecorderOptions::from_scene(&scene)).unwrap();
    rec.record(&sim).unwrap();
    for _ in 0..120 {
        sim.step().unwrap();
        rec.record(&sim).unwrap();
    }
    rec.record_now(&sim).unwrap();
    let report = sim.soil_report().unwrap();
    rec.finish(&"ok").unwrap();

    let bytes = std::fs::read(&path).unwrap();
    let (mut grids, mut shoes) = (Vec::new(), Vec::new());
    for msg in mcap::MessageStream::new(&bytes).unwrap() {
        let msg = msg.unwrap();
        if msg.channel.topic == TOPIC_SOIL_GRID {
            let schema = msg.channel.schema.as_ref().unwrap();
            assert_eq!(schema.name, "foxglove.Grid");
            grids.push(Grid::decode(&msg.data[..]).unwrap());
        } else if msg.channel.topic == TOPIC_SOIL_SHOES {
            assert_eq!(
                msg.channel.schema.as_ref().unwrap().name,
                "tracksim.SoilShoes"
            );
            shoes.push(<SoilShoesMsg as prost::Message>::decode(&msg.data[..]).unwrap());
        }
    }
    // 1 s at 10 Hz: t = 0, 0.1, …, 1.0.
    assert_eq!(grids.len(), (SOIL_RATE_HZ as usize) + 1);
    assert_eq!(shoes.len(), grids.len());
    let g = grids.last().unwrap();
    assert_eq!(g.column_count, 200);
    assert_eq!(g.cell_stride, 12);
    assert_eq!(g.data.len(), 12 * 200 * 100);
    let names: Vec<&str> = g.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["sinkage_m", "rut_m", "pressure_pa"]);
    // The map's deepest node is the report's.
    let deepest = g
        .data
        .chunks(12)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64)
        .fold(0.0, f64::max);
    assert!(
        (deepest - report.max_sinkage_m).abs() < 1e-6,
        "{deepest} vs {}",
        report.max_sinkage_m
    );
    let last = shoes.last().unwrap();
    assert_eq!(last.per, "wheel");
    assert_eq!(last.left.sinkage_m.len(), 7);
    assert!(last.left.pressure_pa[0] > 0.0);
}
