//! The human-readable summary printed after a run.

use dnmm_engine::RunReport;
use dnmm_scenario::{Built, Scenario};
use std::fmt::Write as _;

pub fn summary(
    name: &str,
    scenario: &Scenario,
    built: &Built,
    report: &RunReport,
    wall_s: f64,
    csv: Option<&std::path::Path>,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scenario {name} ({}), {} s at {} s control period",
        scenario.name, scenario.simulation.duration_s, scenario.simulation.control_period_s
    );
    for e in &report.engines {
        let _ = writeln!(s, "[{}] {} ticks to t = {:.3} s", e.name, e.ticks, e.end_s);
        if let Some(o) = &e.last {
            let _ = writeln!(
                s,
                "  platform: l = {:+.3e} m, θ̃ = {:+.3e} rad, s = {:.3} m",
                o.platform.l_m, o.platform.theta_err_rad, o.platform.s_m
            );
            let _ = writeln!(
                s,
                "  arm:      l_m = {:+.3e} m, θ̃_m = {:+.3e} rad, s_m = {:.4} m",
                o.arm.l_m, o.arm.theta_err_rad, o.arm.s_m
            );
            let ee = built.mount.world_from_base_m(&e.last_pose, o.ee_m);
            let _ = writeln!(
                s,
                "  end effector in the world: ({:.4}, {:.4}, {:.4}) m",
                ee.x, ee.y, ee.z
            );
        }
        let _ = writeln!(
            s,
            "  peak inputs: |u1| = {:.3} rad/s, |u2| = {:.3} rad/s (requested {:.3}), |v| = {:.3} m/s, |ω| = {:.3} rad/s",
            e.peak_u_rad_s[0],
            e.peak_u_rad_s[1],
            e.peak_requested_u_rad_s,
            e.peak_platform[0],
            e.peak_platform[1]
        );
        let _ = writeln!(
            s,
            "  min |det K| = {:.3e}, min σ(K) = {:.3e}, limited ticks: {}",
            e.min_abs_det_k, e.min_sigma_k, e.limited_ticks
        );
        if e.singular_passages.is_empty() {
            let _ = writeln!(s, "  no singular passage");
        } else {
            let _ = writeln!(s, "  {} singular passage(s):", e.singular_passages.len());
            for p in e.singular_passages.iter().take(10) {
                let _ = writeln!(
                    s,
                    "    t = {:.3}–{:.3} s, min σ(K) = {:.2e}, peak requested |u| = {:.3e} rad/s",
                    p.start_s, p.end_s, p.min_sigma, p.peak_requested_u_rad_s
                );
            }
            if e.singular_passages.len() > 10 {
                let _ = writeln!(s, "    … {} more", e.singular_passages.len() - 10);
            }
        }
        if let Some(stop) = &e.stop {
            let _ = writeln!(s, "  STOPPED: {stop}");
        }
    }
    let ticks: u64 = report.engines.iter().map(|e| e.ticks).sum();
    let _ = writeln!(
        s,
        "wall time {:.3} s ({:.2e} ticks/s, {:.0}× real time)",
        wall_s,
        ticks as f64 / wall_s.max(1e-9),
        scenario.simulation.duration_s / wall_s.max(1e-9)
    );
    if let Some(p) = csv {
        let _ = writeln!(s, "csv: {}", p.display());
    }
    s
}
