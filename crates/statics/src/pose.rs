use nalgebra::{Rotation3, Vector3};
use tracksim_scene::Station;

/// Pose of the hull on flat ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullPose {
    /// World height of the hull origin (the belly centre), m: the ground clearance there.
    pub clearance_m: f64,
    /// Rotation about y, rad (ISO 8855: positive nose down).
    pub pitch_rad: f64,
    /// Rotation about x, rad (positive right side down).
    pub roll_rad: f64,
}

impl HullPose {
    /// A level hull at the given clearance.
    pub fn level(clearance_m: f64) -> HullPose {
        HullPose {
            clearance_m,
            pitch_rad: 0.0,
            roll_rad: 0.0,
        }
    }

    /// Hull-to-world rotation, pitch then roll (yaw zero).
    pub fn rotation(&self) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::y_axis(), self.pitch_rad)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), self.roll_rad)
    }

    /// World position of a hull-frame point (hull origin above the world origin).
    pub fn to_world(&self, p: &Vector3<f64>) -> Vector3<f64> {
        PoseFrame::new(self).to_world(p)
    }
}

/// A hull pose with its rotation evaluated once, for the many points of one evaluation of the
/// equilibrium (the rotation's sines and cosines were most of the statics' time).
#[derive(Clone, Debug)]
pub(crate) struct PoseFrame {
    pub pose: HullPose,
    pub rotation: Rotation3<f64>,
}

impl PoseFrame {
    pub fn new(pose: &HullPose) -> PoseFrame {
        PoseFrame {
            pose: *pose,
            rotation: pose.rotation(),
        }
    }

    /// [`HullPose::to_world`].
    pub fn to_world(&self, p: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.pose.clearance_m) + self.rotation * p
    }
}

/// The arm angle at which the station's wheel touches flat ground, for the given hull pose; `None`
/// when no arm angle does (the wheel cannot reach the ground, or is buried even at the arm's top).
///
/// Closed form: the wheel centre's world height is `A·cos β + B·sin β + C`, set equal to the wheel
/// radius; of the two roots the one with the wheel below the pivot (|β| ≤ 90°) is taken.
pub fn contact_angle(station: &Station, pose: &HullPose) -> Option<f64> {
    contact_angle_at(station, pose, 0.0)
}

/// [`contact_angle`] on a support at world height `support_z_m` instead of the ground at 0: the
/// arm angle that puts the wheel centre one wheel radius above it (the support is below the
/// ground for a wheel sunk into soil: [`crate::bekker_track`]).
pub fn contact_angle_at(station: &Station, pose: &HullPose, support_z_m: f64) -> Option<f64> {
    contact_angle_in(station, &PoseFrame::new(pose), support_z_m)
}

/// [`contact_angle_at`] in a pose whose rotation is evaluated.
pub(crate) fn contact_angle_in(
    station: &Station,
    frame: &PoseFrame,
    support_z_m: f64,
) -> Option<f64> {
    let pose = &frame.pose;
    let row = frame.rotation.matrix().row(2);
    let (r3x, r3y, r3z) = (row[0], row[1], row[2]);
    let b = station.arm.length_m;
    let d = station.arm.direction.sign();
    let p = station.pivot_m;
    let a = r3x * b * d;
    let bb = -r3z * b;
    let k = station.wheel.radius_m + support_z_m
        - pose.clearance_m
        - r3x * p.x
        - r3y * station.wheel_y_m
        - r3z * p.z;
    let r0 = a.hypot(bb);
    let c = k / r0;
    if !(-1.0..=1.0).contains(&c) {
        return None;
    }
    let delta = bb.atan2(a);
    let half = std::f64::consts::FRAC_PI_2;
    [delta + c.acos(), delta - c.acos()]
        .into_iter()
        .map(|x| {
            (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        })
        .find(|x| (-half..=half).contains(x))
}
