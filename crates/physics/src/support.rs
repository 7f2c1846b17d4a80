//! How the platform carries the robot: the static loads of the drive wheels and the casters
//! with the chassis level, over a full turn of joint 1.
//!
//! The drive wheels hang on springs, so each carries its spring's preload (and its own weight)
//! whatever the arm does; the casters, ahead of and behind the axle, carry the rest and the
//! whole of the arm's moment about the axle. A caster whose share goes below zero lifts and the
//! chassis rocks on three points as the arm swings. Joints 2..n are balanced (the centre of mass
//! of everything beyond each lies on its axis), so only joint 1 moves the robot's centre of mass:
//! turning everything beyond it about its axis sweeps every pose the arm can take. An arm built
//! without its counterweights (`physical.arm.balance_joints = false`) is swept only in its
//! present pose of joints 2..n.

use crate::convert::from_rapier;
use crate::engine::PhysicalEngine;
use nalgebra::{Point3, Rotation3, Unit, Vector3};
use rapier3d::prelude::*;
use std::collections::HashSet;

/// Samples of joint 1's turn.
const TURN_SAMPLES: usize = 360;

/// The static support of the robot on a level floor.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportEnvelope {
    /// Each drive wheel's load on the floor (N): its spring's preload and its own weight.
    pub wheel_n: f64,
    /// Least and most load of the front and of the rear caster (N) over a turn of joint 1.
    pub caster_n: [[f64; 2]; 2],
    /// Joint 1's turn from its present angle where each caster bears least (rad, in [0, 2π)).
    pub caster_least_at_rad: [f64; 2],
}

impl SupportEnvelope {
    /// The least load of either caster (N): below zero the chassis rocks.
    #[must_use]
    pub fn least_caster_n(&self) -> f64 {
        self.caster_n[0][0].min(self.caster_n[1][0])
    }
}

/// The robot's weight as the platform carries it: what stays with the chassis and what turns
/// with joint 1.
#[derive(Clone, Debug)]
pub struct SupportModel {
    /// Each drive wheel's load (N).
    wheel_n: f64,
    /// What the two casters carry together (N).
    casters_n: f64,
    /// Caster distance ahead of and behind the axle (m).
    offset_m: f64,
    /// The weight's moment about the axle of the parts that do not turn with joint 1 (N·m,
    /// positive forward).
    still_moment_n_m: f64,
    /// A point of joint 1's axis, in the chassis frame (m).
    pivot_m: Vector3<f64>,
    /// Joint 1's axis, in the chassis frame.
    axis: Unit<Vector3<f64>>,
    /// Weight (N) and centre of mass from the pivot (m) of each part that turns with joint 1.
    turning: Vec<(f64, Vector3<f64>)>,
}

impl SupportModel {
    /// The front and rear casters' loads (N) with joint 1 turned by `turn_rad` from the pose
    /// the model was taken in.
    #[must_use]
    pub fn caster_loads_n(&self, turn_rad: f64) -> [f64; 2] {
        let turn = Rotation3::from_axis_angle(&self.axis, turn_rad);
        let moment_n_m = self.still_moment_n_m
            + self
                .turning
                .iter()
                .map(|(w, r)| w * (Point3::from(self.pivot_m) + turn * r).x)
                .sum::<f64>();
        // Moments about the axle: front minus rear, times the offset, is the weight's moment.
        let d = self.offset_m;
        [
            0.5 * (self.casters_n + moment_n_m / d),
            0.5 * (self.casters_n - moment_n_m / d),
        ]
    }

    /// Each drive wheel's load (N).
    #[must_use]
    pub fn wheel_n(&self) -> f64 {
        self.wheel_n
    }

    /// The least and most load of each caster over a full turn of joint 1.
    #[must_use]
    pub fn envelope(&self) -> SupportEnvelope {
        let mut caster_n = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
        let mut caster_least_at_rad = [0.0; 2];
        for k in 0..TURN_SAMPLES {
            let phi = std::f64::consts::TAU * k as f64 / TURN_SAMPLES as f64;
            for (i, f) in self.caster_loads_n(phi).into_iter().enumerate() {
                if f < caster_n[i][0] {
                    caster_n[i][0] = f;
                    caster_least_at_rad[i] = phi;
                }
                caster_n[i][1] = caster_n[i][1].max(f);
            }
        }
        SupportEnvelope {
            wheel_n: self.wheel_n,
            caster_n,
            caster_least_at_rad,
        }
    }
}

impl PhysicalEngine {
    /// The static support of the present pose with the chassis level; `None` if the scene has
    /// no joint 1 between the chassis and link 1.
    #[must_use]
    pub fn support_model(&self) -> Option<SupportModel> {
        let world = &self.world;
        let spec = self.robot().spec();
        let g = spec.gravity_m_s2;
        let chassis = self.platform.chassis;
        let to_chassis = world.bodies[chassis].position().inverse();
        // Everything that turns with joint 1: the bodies reached from link 1 without passing
        // through the chassis.
        let link1 = self.arm.links[0];
        let mut turning_bodies = HashSet::from([link1]);
        let mut frontier = vec![link1];
        while let Some(b) = frontier.pop() {
            for (_, b1, b2, _) in crate::joint::all(world).filter(|j| j.1 == b || j.2 == b) {
                let other = if b1 == b { b2 } else { b1 };
                if other != chassis && turning_bodies.insert(other) {
                    frontier.push(other);
                }
            }
        }
        // Joint 1's frame on the chassis: its origin on the axis, its x axis the axis.
        let joint1 = *self.arm.joints.first()?;
        let [body1, _] = joint1.bodies(world)?;
        let data = joint1.data(world)?;
        let frame = if body1 == chassis {
            data.local_frame1
        } else {
            data.local_frame2
        };
        let pivot_m = from_rapier(frame.translation);
        let axis = Unit::new_normalize(from_rapier(frame.rotation * Vector::X));
        let (mut weight_n, mut still_moment_n_m) = (0.0, 0.0);
        let mut turning = Vec::new();
        for (h, b) in world.bodies.iter() {
            if !b.is_dynamic() {
                continue;
            }
            let w = b.mass() * g;
            let c = from_rapier(to_chassis * b.center_of_mass());
            weight_n += w;
            if turning_bodies.contains(&h) {
                turning.push((w, c - pivot_m));
            } else {
                still_moment_n_m += w * c.x;
            }
        }
        let platform = &spec.platform;
        let wheel_n = platform.wheel_preload_n + self.platform.parts.wheel.mass_model().mass_kg * g;
        Some(SupportModel {
            wheel_n,
            casters_n: weight_n - 2.0 * wheel_n,
            offset_m: platform.caster_offset_m,
            still_moment_n_m,
            pivot_m,
            axis,
            turning,
        })
    }

    /// The static loads of the wheels and casters with the chassis level, over a full turn of
    /// joint 1 from the present pose (the other joints held: they are balanced).
    #[must_use]
    pub fn support_envelope(&self) -> Option<SupportEnvelope> {
        self.support_model().map(|m| m.envelope())
    }
}
