//! The track part of the settle report: both loops' sensors with where each shoe is and which
//! wheel stands on it.

use rapier3d_f64::prelude::*;

use super::pad::{self, TrackRun, WheelOnShoe};
use super::sensors::{TrackSideReport, max_penetration};
use super::side::TrackSide;
use crate::bodies::PerSide;
use crate::station::RoadStation;

/// The track part of the settle report.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrackReport {
    /// Shoes in each loop.
    pub shoes_per_side: u32,
    /// Largest pin separation, both sides, m.
    pub max_pin_gap_m: f64,
    /// Deepest contact penetration (shoe–ground, wheel–shoe, tooth–connector), m.
    pub max_penetration_m: f64,
    /// Tensioner spring force, N.
    pub tensioner_force_n: PerSide<f64>,
    /// Tensioner extension, m.
    pub tensioner_travel_m: PerSide<f64>,
    /// Tension per pin, N.
    pub tension_n: PerSide<Vec<f64>>,
    /// Ground normal force per shoe, N.
    pub shoe_ground_force_n: PerSide<Vec<f64>>,
    /// Mean pad pressure per shoe, Pa.
    pub shoe_pressure_pa: PerSide<Vec<f64>>,
    /// Tension from the tensioner's balance on the idler, N.
    pub idler_balance_tension_n: PerSide<f64>,
    /// Tension of the top strand leaving the idler, N.
    pub idler_top_strand_tension_n: PerSide<f64>,
    /// Loop force-balance residual, N.
    pub loop_force_residual_n: PerSide<f64>,
    /// Part of the loop each shoe is in (`bottom`, `top`, `sprocket`, `idler`, `front`, `rear`).
    pub shoe_run: PerSide<Vec<TrackRun>>,
    /// Every road wheel's normal force on every shoe it stands on (the instrumented pad's
    /// platform-up reading, for every shoe).
    pub wheel_on_shoe: PerSide<Vec<WheelOnShoe>>,
}

impl TrackReport {
    /// The report of both loops from their sensors `[left, right]`.
    pub(crate) fn new(
        world: &PhysicsWorld,
        hull: RigidBodyHandle,
        tracks: &[TrackSide],
        [l, r]: [TrackSideReport; 2],
        stations: &[RoadStation],
    ) -> TrackReport {
        let n = tracks[0].track.shoes_per_side as usize;
        let runs = |i: usize| -> Vec<_> {
            (0..n)
                .map(|k| pad::track_run(world, hull, &tracks[i], k))
                .collect()
        };
        let on_shoes = |i: usize| pad::wheels_on_shoes(world, &tracks[i], stations);
        let pair = |left, right| PerSide { left, right };
        TrackReport {
            shoes_per_side: tracks[0].track.shoes_per_side,
            max_pin_gap_m: l.max_pin_gap_m.max(r.max_pin_gap_m),
            max_penetration_m: max_penetration(world),
            tensioner_force_n: pair(l.tensioner_force_n, r.tensioner_force_n),
            tensioner_travel_m: pair(l.tensioner_travel_m, r.tensioner_travel_m),
            idler_balance_tension_n: pair(l.idler_balance_tension_n, r.idler_balance_tension_n),
            idler_top_strand_tension_n: pair(
                l.idler_top_strand_tension_n,
                r.idler_top_strand_tension_n,
            ),
            loop_force_residual_n: pair(l.loop_force_residual_n, r.loop_force_residual_n),
            tension_n: PerSide {
                left: l.tension_n,
                right: r.tension_n,
            },
            shoe_ground_force_n: PerSide {
                left: l.shoe_ground_force_n,
                right: r.shoe_ground_force_n,
            },
            shoe_pressure_pa: PerSide {
                left: l.shoe_pressure_pa,
                right: r.shoe_pressure_pa,
            },
            shoe_run: PerSide {
                left: runs(0),
                right: runs(1),
            },
            wheel_on_shoe: PerSide {
                left: on_shoes(0),
                right: on_shoes(1),
            },
        }
    }
}
