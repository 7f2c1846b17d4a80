//! Targets: configurations of the 3-link arm with the end effector on the path, to steer to
//! (with orientation: those with l_m = 0 and θ̃_m = 0, per elbow branch and sample of s).

use crate::angle::wrap_to_pi;
use crate::arm::{ArmGeometry, measure_arm, singular_values};
use crate::path::Path;
use nalgebra::Vector2;

/// A configuration on the path to steer to, and how good it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Target {
    pub(super) q: [f64; 3],
    /// σ_min(K_l) there (orientation) or how long s then advances at speed (s, no orientation).
    pub(super) merit: f64,
    /// The orbit's direction of motion there (no orientation): following starts along it, so
    /// an entry just past a fold is not followed the other way.
    pub(super) direction: Option<[f64; 2]>,
}

/// Two-link inverse kinematics of the first two links to put joint 3 at `wrist`, both elbows.
fn two_link_ik(l1: f64, l2: f64, wrist: Vector2<f64>) -> Vec<[f64; 2]> {
    let r2 = wrist.norm_squared();
    let c = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if !(-1.0..=1.0).contains(&c) {
        return Vec::new();
    }
    [1.0, -1.0]
        .iter()
        .map(|b| {
            let q2 = b * c.acos();
            let q1 = wrist.y.atan2(wrist.x) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
            [wrap_to_pi(q1), q2]
        })
        .collect()
}

/// Arc lengths of the part of `path` the arm can reach, `count` samples.
fn reachable_samples(path: &dyn Path, reach_m: f64, count: usize) -> Vec<f64> {
    let (from, to) = if path.is_closed() {
        (0.0, path.length_m())
    } else {
        let centre = path.project_global(Vector2::zeros()).s_m;
        let (mut from, mut to) = (centre - reach_m, centre + reach_m);
        if path.length_m().is_finite() {
            from = from.max(0.0);
            to = to.min(path.length_m());
        }
        (from, to)
    };
    let closed = path.is_closed();
    (0..count)
        .map(|i| {
            let d = if closed { count } else { count - 1 };
            from + (to - from) * i as f64 / d.max(1) as f64
        })
        .collect()
}

/// The configurations with the end effector on the path at `s` and orientation `phi`.
pub(super) fn on_path(
    geometry: &ArmGeometry,
    path: &dyn Path,
    s_m: f64,
    phi_rad: f64,
) -> Vec<[f64; 3]> {
    let l = geometry.link_lengths_m();
    let wrist = path.point_m(s_m) - l[2] * Vector2::new(phi_rad.cos(), phi_rad.sin());
    two_link_ik(l[0], l[1], wrist)
        .into_iter()
        .map(|[q1, q2]| [q1, q2, wrap_to_pi(phi_rad - q1 - q2)])
        .collect()
}

/// The targets with orientation: on the path with l_m = 0 and θ̃_m = 0 at 90 samples of the
/// reachable part of s, both elbows, each with σ_min(K_l) there as its merit.
pub(super) fn orientation_targets(geometry: &ArmGeometry, path: &dyn Path) -> Vec<Target> {
    let mut targets = Vec::new();
    for s in reachable_samples(path, geometry.reach_m(), 90) {
        let phi = path.tangent_angle_rad(s);
        for q in on_path(geometry, path, s, phi) {
            let (e, jac) = measure_arm(geometry, path, &q, s);
            if e.l_m.abs() < 1e-9 && e.theta_err_rad.abs() < 1e-9 {
                targets.push(Target {
                    q,
                    merit: singular_values(&jac.k_l).1,
                    direction: None,
                });
            }
        }
    }
    targets
}
