//! The no-orientation entry search: kernel-following orbits integrated on the ideal model,
//! and the points of them from which s advances at speed for longest ([`follow_entries`]).

use super::ON_PATH_L_M;
use super::StrategyConfig;
use super::phase::follow_command;
use super::targets::{Target, on_path};
use crate::arm::{ArmGeometry, measure_arm};
use crate::path::Path;
use nalgebra::Vector2;
use std::sync::{Arc, Mutex, OnceLock};

/// Process-wide cache of entry tables (they depend only on geometry, path and law, and take
/// a fraction of a second to integrate; sweeps build many controllers of one arm).
pub(super) type EntryCache = Mutex<Vec<(String, Arc<Vec<Target>>)>>;
pub(super) static ENTRY_CACHE: OnceLock<EntryCache> = OnceLock::new();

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
pub(super) fn follow_entries(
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
                        config.follow_lambda_per_s,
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
                    // stays ≥ 95 % of v2 (not only the mean over the whole stretch), and the
                    // orbit stays on the path.
                    // Past the warm-up no half second may crawl either (a fold there makes the
                    // motion sensitive: the plant may turn back where the model went on).
                    let fails = |h: usize| {
                        let sb = samples[a + h].s_m;
                        let rate = |from: f64, span: f64| (sb - from) * v2_m_s.signum() / span;
                        let slow = rate(entry.s_m, h as f64 * dt) < 0.95 * v2_m_s.abs()
                            || rate(samples[a + h - 1].s_m, dt) < 0.3 * v2_m_s.abs();
                        (h >= warm_up && slow) || samples[a + h].l_m >= ON_PATH_L_M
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
