//! The entry table: what the strategy steers to, computed once per arm, path and law
//! ([`EntryTable`]); and the no-orientation entry search behind it: kernel-following orbits
//! integrated on the ideal model, and the points of them from which s advances at speed for
//! longest ([`follow_entries`]).

use super::targets::{Target, on_path, orientation_targets};
use super::{ON_PATH_L_M, StrategyConfig, phase::follow_command};
use crate::arm::{ArmGeometry, ArmLaw, measure_arm};
use crate::error::ControlError;
use crate::path::{Path, PathValue};
use nalgebra::Vector2;

/// The inputs an [`EntryTable`] is computed from: the arm geometry, the path, and without
/// orientation v2 and the two [`StrategyConfig`] fields the orbits depend on
/// (`follow_lambda_per_s`, `u_max_rad_s`). With orientation the targets depend on the
/// geometry and the path alone.
///
/// Compared with `==`: the geometry and the path by their own equality, the three numbers bit
/// for bit (`f64::to_bits`: v2 = −0.0 and 0.0 give different orbits, through v2's sign). A path
/// of a type outside this crate (not a [`crate::Line`], [`crate::Circle`] or
/// [`crate::Composite`]) cannot be compared: a key of one equals no key, not even itself.
#[derive(Clone, Debug)]
pub struct EntryKey {
    geometry: ArmGeometry,
    path: Option<PathValue>,
    /// `None` with orientation.
    following: Option<Following>,
}

/// The inputs of the no-orientation search besides geometry and path.
#[derive(Clone, Copy, Debug)]
struct Following {
    v2_m_s: f64,
    follow_lambda_per_s: f64,
    u_max_rad_s: f64,
}

impl PartialEq for Following {
    fn eq(&self, other: &Self) -> bool {
        self.v2_m_s.to_bits() == other.v2_m_s.to_bits()
            && self.follow_lambda_per_s.to_bits() == other.follow_lambda_per_s.to_bits()
            && self.u_max_rad_s.to_bits() == other.u_max_rad_s.to_bits()
    }
}

impl PartialEq for EntryKey {
    fn eq(&self, other: &Self) -> bool {
        self.geometry == other.geometry
            && self.path.is_some()
            && self.path == other.path
            && self.following == other.following
    }
}

impl EntryKey {
    /// The key of the table for `geometry`, `path`, `law` and `config` (of which only the
    /// fields above matter).
    #[must_use]
    pub fn new(
        geometry: &ArmGeometry,
        path: &dyn Path,
        law: &ArmLaw,
        config: &StrategyConfig,
    ) -> Self {
        Self {
            geometry: geometry.clone(),
            path: PathValue::of(path),
            following: match *law {
                ArmLaw::Orientation { .. } => None,
                ArmLaw::NoOrientation { v2_m_s, .. } => Some(Following {
                    v2_m_s,
                    follow_lambda_per_s: config.tuning.follow_lambda_per_s,
                    u_max_rad_s: config.u_max_rad_s,
                }),
            },
        }
    }
}

/// The configurations the strategy chooses from for one arm, path and law: with orientation
/// the targets on the path with l_m = θ̃_m = 0, without it the entries of kernel-following
/// orbits (a fraction of a second to integrate). A value, computed once by [`EntryTable::new`]
/// and shared: [`crate::Strategy::new`] builds its own; code that builds many controllers of one
/// arm and path (sweeps over gains, periods, noise, starts) builds one table, keeps it in an
/// [`Arc`](std::sync::Arc) and passes a clone of it to [`crate::Strategy::with_entries`] for
/// each, which checks that it [`fits`](EntryTable::fits). Only the inputs named in
/// [`EntryKey`] must stay the same across the sweep; every other field of [`StrategyConfig`]
/// may vary.
///
/// ```
/// use dnmm_control::{ArmGeometry, ArmLaw, Circle, EntryTable, Strategy, StrategyConfig, Turn};
/// use nalgebra::{Matrix2, Vector2};
/// use std::sync::Arc;
///
/// let arm = ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.0])?;
/// let path = Circle::new(Vector2::new(1.0, 0.6), 0.25, Turn::Right, 0.0)?;
/// let law = ArmLaw::orientation(Matrix2::identity())?;
/// let entries = Arc::new(EntryTable::new(&arm, &path, &law, &StrategyConfig::new(1e-3, 3.0))?);
/// for steer_gain in [0.25, 0.5, 1.0] {
///     let mut config = StrategyConfig::new(1e-3, 3.0);
///     config.tuning.steer_gain = steer_gain;
///     let strategy = Strategy::with_entries(&arm, &path, &law, config, Arc::clone(&entries))?;
///     assert_eq!(strategy.target_count(), entries.target_count());
/// }
/// # Ok::<(), dnmm_control::ControlError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct EntryTable {
    key: EntryKey,
    pub(super) targets: Vec<Target>,
}

impl EntryTable {
    /// The targets (orientation) or entries (no orientation) for `geometry`, `path`, `law` and
    /// the fields of `config` named in [`EntryKey`].
    ///
    /// # Errors
    /// An arm that is not 3 links; without orientation, a `u_max_rad_s` or
    /// `follow_lambda_per_s` that is not finite and positive; a path with no reachable
    /// configuration to steer to.
    pub fn new(
        geometry: &ArmGeometry,
        path: &dyn Path,
        law: &ArmLaw,
        config: &StrategyConfig,
    ) -> Result<Self, ControlError> {
        super::check_three_links(geometry)?;
        let targets = match *law {
            ArmLaw::Orientation { .. } => orientation_targets(geometry, path),
            ArmLaw::NoOrientation { v2_m_s, .. } => {
                for (field, v) in [
                    ("arm.strategy.u_max_rad_s", config.u_max_rad_s),
                    (
                        "arm.strategy.follow_lambda_per_s",
                        config.tuning.follow_lambda_per_s,
                    ),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(ControlError::invalid(field, v, "must be finite and > 0"));
                    }
                }
                follow_entries(geometry, path, v2_m_s, config)
            }
        };
        if targets.is_empty() {
            return Err(ControlError::invalid(
                "arm.path",
                format!("{path:?}"),
                "no configuration of the arm puts its end effector on this path (with the \
                 path's orientation, or moving along it): nothing to steer to",
            ));
        }
        Ok(Self {
            key: EntryKey::new(geometry, path, law, config),
            targets,
        })
    }

    /// The inputs the table was computed from.
    #[must_use]
    pub fn key(&self) -> &EntryKey {
        &self.key
    }

    /// Whether the table is the one [`EntryTable::new`] would compute for these inputs: its
    /// key equals theirs.
    #[must_use]
    pub fn fits(
        &self,
        geometry: &ArmGeometry,
        path: &dyn Path,
        law: &ArmLaw,
        config: &StrategyConfig,
    ) -> bool {
        self.key == EntryKey::new(geometry, path, law, config)
    }

    /// Number of targets (orientation) or entries (no orientation).
    #[must_use]
    pub fn target_count(&self) -> usize {
        self.targets.len()
    }
}

/// Orbit length and sampling of the entry search (s).
const ORBIT_S: f64 = 120.0;
const ORBIT_DT_S: f64 = 0.01;
const SAMPLE_EVERY: usize = 50;
const LATEST_ENTRY_S: f64 = 30.0;
const LONGEST_GOOD_S: f64 = 90.0;
const SHORTEST_GOOD_S: f64 = 10.0;
/// Means of ṡ over less than this are not judged (the start of a stretch may be slow).
const WARM_UP_S: f64 = 5.0;
/// An entry's first seconds keep |det K_s| at least this: near a fold the law needs inputs at
/// the bound and amplifies any difference between plant and model by 1/det K_s (measured on
/// the physical arm: entries at det K_s ≈ 0.01–0.04 left the path within 0.3 s).
const ENTRY_MIN_DET: f64 = 0.1;
const ENTRY_WELL_S: f64 = 2.0;
/// A good stretch ends where the orbit comes this close to a fold (|det K_s|): there the plant,
/// a little off the model's orbit, may cross the fold and turn back where the model went on.
const FOLD_MARGIN_DET: f64 = 0.05;

/// A point of a kernel-following orbit, every `SAMPLE_EVERY` integration steps.
struct OrbitSample {
    q: [f64; 3],
    s_m: f64,
    /// |l_m| (m).
    l_m: f64,
    direction: [f64; 2],
    det_k_s: f64,
}

/// Entries for the no-orientation mode: points of kernel-following orbits on the ideal model,
/// each with how long s then advances at ≥ 95 % of v2 while staying on the path.
fn follow_entries(
    geometry: &ArmGeometry,
    path: &dyn Path,
    v2_m_s: f64,
    config: &StrategyConfig,
) -> Vec<Target> {
    let sections: Vec<f64> = if path.is_closed() {
        vec![0.0, 0.5 * path.length_m()]
    } else {
        vec![path.project_global(Vector2::zeros()).s_m]
    };
    let mut entries = Vec::new();
    let steps = (ORBIT_S / ORBIT_DT_S).round() as usize;
    for s0 in sections {
        for j in 0..24 {
            let phi = -std::f64::consts::PI + std::f64::consts::TAU * f64::from(j) / 24.0;
            for q0 in on_path(geometry, path, s0, phi) {
                let mut q = q0;
                let mut s_guess = s0;
                let mut dir: Option<[f64; 2]> = None;
                let mut samples: Vec<OrbitSample> = Vec::with_capacity(steps / 50 + 1);
                let rate = |q: &[f64], s_guess: f64, dir: Option<[f64; 2]>| {
                    let (e, jac) = measure_arm(geometry, path, q, s_guess);
                    let (u, w) = follow_command(
                        &jac,
                        e.l_m,
                        dir,
                        v2_m_s,
                        config.tuning.follow_lambda_per_s,
                        config.u_max_rad_s,
                    );
                    let mut d = [0.0; 3];
                    geometry.joint_rates(
                        q,
                        crate::ArmInput {
                            u1_rad_s: u[0],
                            u2_rad_s: u[1],
                        },
                        &mut d,
                    );
                    (d, w, e, jac.k_s.determinant())
                };
                for k in 0..=steps {
                    let (k1, w, e, det) = rate(&q, s_guess, dir);
                    s_guess = e.s_m;
                    if k % SAMPLE_EVERY == 0 {
                        samples.push(OrbitSample {
                            q,
                            s_m: e.s_m,
                            l_m: e.l_m.abs(),
                            direction: w,
                            det_k_s: det,
                        });
                    }
                    if k == steps || !e.in_region {
                        break;
                    }
                    let h = ORBIT_DT_S;
                    let at = |d: &[f64; 3], f: f64| -> [f64; 3] {
                        [0, 1, 2].map(|i| q[i] + f * h * d[i])
                    };
                    let (k2, ..) = rate(&at(&k1, 0.5), s_guess, Some(w));
                    let (k3, ..) = rate(&at(&k2, 0.5), s_guess, Some(w));
                    let (k4, ..) = rate(&at(&k3, 1.0), s_guess, Some(w));
                    for i in 0..3 {
                        q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    }
                    dir = Some(w);
                }
                let dt = ORBIT_DT_S * SAMPLE_EVERY as f64;
                let latest = (LATEST_ENTRY_S / dt) as usize;
                let warm_up = (WARM_UP_S / dt) as usize;
                let well = (ENTRY_WELL_S / dt) as usize;
                for (a, entry) in samples.iter().enumerate().take(latest + 1) {
                    if samples[a..samples.len().min(a + well + 1)]
                        .iter()
                        .any(|p| p.det_k_s.abs() < ENTRY_MIN_DET)
                    {
                        continue;
                    }
                    let longest = ((LONGEST_GOOD_S / dt) as usize).min(samples.len() - 1 - a);
                    // The good stretch from here: every mean ṡ from here on, past a warm-up,
                    // stays ≥ 95 % of v2 (not only the mean over the whole stretch), the orbit
                    // stays on the path and its samples keep |det K_s| ≥ FOLD_MARGIN_DET.
                    // Past the warm-up no half second may crawl either (a fold there makes the
                    // motion sensitive: the plant may turn back where the model went on).
                    let fails = |h: usize| {
                        let sb = samples[a + h].s_m;
                        let rate = |from: f64, span: f64| (sb - from) * v2_m_s.signum() / span;
                        let slow = rate(entry.s_m, h as f64 * dt) < 0.95 * v2_m_s.abs()
                            || rate(samples[a + h - 1].s_m, dt) < 0.3 * v2_m_s.abs();
                        (h >= warm_up && slow)
                            || samples[a + h].l_m >= ON_PATH_L_M
                            || samples[a + h].det_k_s.abs() < FOLD_MARGIN_DET
                    };
                    let end = (1..=longest).find(|&h| fails(h)).unwrap_or(longest);
                    if end as f64 * dt >= SHORTEST_GOOD_S {
                        entries.push(Target {
                            q: entry.q,
                            merit: end as f64 * dt,
                            direction: Some(entry.direction),
                        });
                    }
                }
            }
        }
    }
    entries
}
