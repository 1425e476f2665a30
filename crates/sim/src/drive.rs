//! The drive-over experiment: the settled vehicle driven forward by its speed-controlled sprockets
//! at creep speed for a distance, so that the instrumented pad is carried round under every road
//! wheel (docs/instrumented-pad.md).

use std::time::Instant;

use tracksim_scene::{Drive, Side};

use crate::{SimError, Simulation};

/// A pin opening wider than this during a drive stops it: the track has come apart, m.
pub const DRIVE_MAX_PIN_GAP_M: f64 = 0.02;
/// A drive that has not covered its distance within `distance / speed + ramp + this` stops with an
/// error (the sprockets slip or stall), s.
pub const DRIVE_SLACK_S: f64 = 10.0;

/// Result of [`Simulation::drive`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DriveReport {
    /// Commanded speed, m/s.
    pub speed_mps: f64,
    /// Distance asked for, m.
    pub target_distance_m: f64,
    /// Distance driven (hull origin along its starting heading), m.
    pub distance_m: f64,
    /// Simulated time of the drive, s.
    pub drive_sim_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Sprocket rate commanded at full speed (about the hull's +y), rad/s.
    pub sprocket_rate_rad_s: f64,
    /// Torque limit of each sprocket's speed control, N·m.
    pub max_sprocket_torque_nm: f64,
    /// Mean speed after the ramp, m/s.
    pub mean_speed_mps: f64,
    /// Largest pin separation seen during the drive, m.
    pub max_pin_gap_m: f64,
}

impl Simulation {
    /// Distance driven since [`Simulation::drive`] started (0 before), m.
    pub fn drive_distance_m(&self) -> f64 {
        self.hull.drive_distance_m(&self.world)
    }

    /// Drive the vehicle forward as `drive` says: release the sprocket brakes and put both
    /// sprockets under speed control (the rate ramps up over `drive.ramp_s`, the torque is limited),
    /// until the hull has covered `drive.distance_m`. The settling aids that drag on absolute
    /// velocities (hull and track-body damping) are switched off; the arm dampers (on the arm rate
    /// relative to the hull) and the tensioner damper stay; releasing the sprockets ends
    /// `[track.settle]`'s settings ([`Simulation::end_settle_settings`]). `observer(sim, distance_m,
    /// fraction)` sees every step and returns whether to go on.
    pub fn drive(
        &mut self,
        drive: &Drive,
        mut observer: impl FnMut(&Simulation, f64, f64) -> bool,
    ) -> Result<DriveReport, SimError> {
        if !self.has_track() {
            return Err(SimError::Scene(
                "the drive-over needs the track (its sprockets drive the vehicle)".into(),
            ));
        }
        let wall = Instant::now();
        let dt = self.dt_s();
        let radius = self.tracks[0].track.sprocket.pitch_radius_m;
        // Positive rate about the hull's +y moves the sprocket's top forwards relative to the hull:
        // the top run forwards, the bottom run backwards, the vehicle forwards.
        let rate = drive.speed_mps / radius;
        let torque = drive.max_sprocket_torque_nm.unwrap_or_else(|| {
            let mu = self.scene.terrain.friction_coefficient;
            mu * 0.5 * self.weight_n() * radius
        });
        // The verification switched every aid off; the drive keeps the arm and tensioner dampers
        // (as requested in the options) and drops the drag aids. Without the dampers the paper
        // vehicle's drive fails (a wheel off the ground at 8.9 m; issue 20, item 7 open).
        self.set_aids_enabled(self.aids_requested);
        self.set_drag_aids(false);
        // The hull will travel: the distance along its heading, and the excursion check widened.
        self.hull.start_drive(&self.world, drive.distance_m);
        for side in [Side::Left, Side::Right] {
            self.set_sprocket_brake(side, false);
        }
        let (t0, steps0) = (self.time_s, self.steps);
        let limit_s = drive.distance_m / drive.speed_mps + drive.ramp_s + DRIVE_SLACK_S;
        let mut max_gap: f64 = 0.0;
        let mut after_ramp: Option<(f64, f64)> = None;
        loop {
            let t = self.time_s - t0;
            let ramp = if drive.ramp_s > 0.0 {
                ((t + dt) / drive.ramp_s).min(1.0)
            } else {
                1.0
            };
            for side in [Side::Left, Side::Right] {
                self.set_sprocket_speed(side, Some((rate * ramp, torque)));
            }
            self.step()?;
            let gap = self.max_pin_gap_m().unwrap_or(0.0);
            max_gap = max_gap.max(gap);
            if gap > DRIVE_MAX_PIN_GAP_M {
                return Err(SimError::Diverged {
                    what: format!(
                        "the track came apart during the drive: a pin opened {:.1} mm (limit {:.0} mm)",
                        gap * 1e3,
                        DRIVE_MAX_PIN_GAP_M * 1e3
                    ),
                    time_s: self.time_s,
                });
            }
            let d = self.drive_distance_m();
            let t = self.time_s - t0;
            if t >= drive.ramp_s && after_ramp.is_none() {
                after_ramp = Some((t, d));
            }
            if !observer(self, d, (d / drive.distance_m).clamp(0.0, 1.0)) {
                return Err(SimError::Interrupted {
                    time_s: self.time_s,
                });
            }
            if d >= drive.distance_m {
                break;
            }
            if t > limit_s {
                return Err(SimError::Diverged {
                    what: format!(
                        "the drive stalled: {d:.3} m of {} m after {t:.1} s at {:.3} m/s commanded (the sprockets slip or their torque limit of {:.0} N·m is too low)",
                        drive.distance_m, drive.speed_mps, torque
                    ),
                    time_s: self.time_s,
                });
            }
        }
        let t = self.time_s - t0;
        let d = self.drive_distance_m();
        let mean_speed = match after_ramp {
            Some((ta, da)) if t > ta => (d - da) / (t - ta),
            _ => d / t.max(dt),
        };
        Ok(DriveReport {
            speed_mps: drive.speed_mps,
            target_distance_m: drive.distance_m,
            distance_m: d,
            drive_sim_s: t,
            steps: self.steps - steps0,
            wall_s: wall.elapsed().as_secs_f64(),
            sprocket_rate_rad_s: rate,
            max_sprocket_torque_nm: torque,
            mean_speed_mps: mean_speed,
            max_pin_gap_m: max_gap,
        })
    }

    /// Switch the settling aids that drag on absolute velocities (hull, track-body and, over soil,
    /// road-wheel spin damping) on or off, leaving the arm dampers as they are.
    pub fn set_drag_aids(&mut self, on: bool) {
        self.drag_aids_on = on;
        self.apply_drag_aids();
    }
}
