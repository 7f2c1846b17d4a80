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

/// The scene inventory, as text or JSON.
pub fn inventory(engine: &dnmm_physics::engine::PhysicalEngine, json: bool) -> String {
    use dnmm_physics::rapier3d::prelude::*;
    let world = &engine.world;
    let v3 = |v: Vector| [f64::from(v.x), f64::from(v.y), f64::from(v.z)];
    let bodies: Vec<serde_json::Value> = engine
        .named_bodies()
        .iter()
        .map(|(h, name)| {
            let b = &world.bodies[*h];
            serde_json::json!({ "name": name, "mass_kg": b.mass(), "position_m": v3(b.translation()), "fixed": b.is_fixed() })
        })
        .collect();
    let joints: Vec<serde_json::Value> = world
        .impulse_joints
        .iter()
        .map(|(_, j)| {
            let locked = j.data.locked_axes;
            let kind = if locked == JointAxesMask::LOCKED_REVOLUTE_AXES {
                "revolute"
            } else if locked == JointAxesMask::LOCKED_PRISMATIC_AXES {
                "prismatic"
            } else if locked == JointAxesMask::LOCKED_SPHERICAL_AXES {
                "spherical"
            } else {
                "generic"
            };
            serde_json::json!({ "kind": kind, "body1": engine.body_name(j.body1()), "body2": engine.body_name(j.body2()) })
        })
        .collect();
    let colliders: Vec<serde_json::Value> = world
        .colliders
        .iter()
        .map(|(_, c)| {
            let body = c
                .parent()
                .map_or_else(|| "none".to_owned(), |h| engine.body_name(h));
            let shape = match c.shape().as_ball() {
                Some(b) => serde_json::json!({ "ball_radius_m": b.radius }),
                None => serde_json::json!("cuboid"),
            };
            serde_json::json!({ "body": body, "shape": shape, "friction": c.friction() })
        })
        .collect();
    let mut contacts: Vec<serde_json::Value> = engine
        .arm
        .contacts
        .iter()
        .map(|c| serde_json::json!({ "name": c.name, "bodies": c.colliders.map(|h| world.colliders[h].parent().map_or_else(String::new, |b| engine.body_name(b))) }))
        .collect();
    for (side, _) in ["left wheel", "right wheel"]
        .iter()
        .zip(engine.platform.wheel_colliders)
    {
        contacts.push(serde_json::json!({ "name": format!("{side} – ground"), "bodies": [side.to_string(), "ground".to_string()] }));
    }
    for side in ["front caster", "rear caster"] {
        contacts.push(
            serde_json::json!({ "name": format!("{side} – ground"), "bodies": [side, "ground"] }),
        );
    }
    let actuators = engine.actuators();
    let springs: Vec<serde_json::Value> = engine.arm.springs.iter().map(|(n, f)| serde_json::json!({ "name": n, "preload_n": f, "stiffness_n_m": engine.arm.spec.spring_n_m })).collect();
    let doc = serde_json::json!({
        "bodies": bodies,
        "joints": joints,
        "colliders": colliders,
        "contacts": contacts,
        "actuators": actuators,
        "springs": springs,
        "gear_ratios": engine.gear_ratios(),
        "delta_rad": engine.arm.delta_rad,
    });
    if json {
        return format!("{doc:#}\n");
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} bodies, {} joints, {} colliders",
        bodies.len(),
        joints.len(),
        colliders.len()
    );
    let _ = writeln!(s, "actuators ({}):", actuators.len());
    for a in &actuators {
        let _ = writeln!(s, "  {a}");
    }
    let _ = writeln!(s, "contacts the mechanism relies on ({}):", contacts.len());
    for c in &contacts {
        let _ = writeln!(s, "  {}", c["name"].as_str().unwrap_or_default());
    }
    let _ = writeln!(
        s,
        "springs ({}), constant targets, {} N/m:",
        springs.len(),
        engine.arm.spec.spring_n_m
    );
    for (n, f) in &engine.arm.springs {
        let _ = writeln!(s, "  {n}: {f:.1} N");
    }
    let _ = writeln!(
        s,
        "gear ratios a_2..a_n from the geometry: {:?}",
        engine.gear_ratios()
    );
    let _ = writeln!(s, "bodies:");
    for b in &bodies {
        let mass = if b["fixed"].as_bool().unwrap_or(false) {
            "fixed".to_owned()
        } else {
            format!("{:.3} kg", b["mass_kg"].as_f64().unwrap_or(0.0))
        };
        let _ = writeln!(s, "  {} ({mass})", b["name"].as_str().unwrap_or_default());
    }
    s
}
