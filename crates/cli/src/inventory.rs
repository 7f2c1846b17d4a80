//! `dnmm inspect`: the physical scene's inventory, as text or JSON.

use crate::args::ScenarioArgs;
use crate::exit::Failure;
use dnmm_physics::inventory::Inventory;
use dnmm_scenario::{Engines, GearRatios};
use std::fmt::Write as _;
use std::process::ExitCode;

/// Builds the physical robot of the scenario and prints what it is made of.
pub fn inspect(args: &ScenarioArgs, json: bool) -> Result<ExitCode, Failure> {
    let session = args.session(Engines::Physical)?;
    for w in &session.built().warnings {
        eprintln!("warning: {w}");
    }
    let Some(engine) = session.physical() else {
        return Err(crate::exit::input(anyhow::anyhow!(
            "the scenario has no physical robot"
        )));
    };
    let built = session.built();
    let design = GearDesign {
        requested: match &session.scenario().arm.gear_ratios {
            GearRatios::Listed(v) => Some(v.clone()),
            GearRatios::From(_) => None,
        },
        input_radii_m: built.robot.input_radii_m().to_vec(),
        designed: matches!(session.scenario().arm.gear_ratios, GearRatios::Listed(_))
            && session.scenario().physical.arm.input_radii_m.is_empty(),
    };
    print!("{}", format(&engine.inventory(), &design, json));
    Ok(ExitCode::SUCCESS)
}

/// Where the gears' ratios come from: the scenario's request and the input wheels chosen.
struct GearDesign {
    /// `arm.gear_ratios` as listed; `None` for `"geometry"`.
    requested: Option<Vec<f64>>,
    /// The input wheels' radii of gears 1..n−1 (m).
    input_radii_m: Vec<f64>,
    /// Whether they were designed for the request (`physical.arm.input_radii_m` left out).
    designed: bool,
}

fn format(inv: &Inventory, design: &GearDesign, json: bool) -> String {
    if json {
        let doc = serde_json::json!({
            "bodies": inv.bodies.iter().map(|b| serde_json::json!({
                "name": b.name,
                "mass_kg": b.mass_kg,
                "position_m": b.position_m,
                "fixed": b.fixed,
                "solids": b.solids.iter().map(|p| {
                    let mut shape = serde_json::Map::new();
                    shape.insert("kind".to_owned(), serde_json::json!(p.shape));
                    for (k, v) in &p.dimensions_m {
                        shape.insert(k.clone(), serde_json::json!(v));
                    }
                    serde_json::json!({
                        "part": p.part,
                        "shape": shape,
                        "material": p.material,
                        "density_kg_m3": p.density_kg_m3,
                        "mass_kg": p.mass_kg,
                    })
                }).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "joints": inv.joints.iter().map(|j| serde_json::json!({ "kind": j.kind, "body1": j.bodies[0], "body2": j.bodies[1], "solver_rows": j.solver_rows })).collect::<Vec<_>>(),
            "colliders": inv.colliders.iter().map(|c| {
                let shape = c.ball_radius_m.map_or_else(|| serde_json::json!("cuboid"), |r| serde_json::json!({ "ball_radius_m": r }));
                serde_json::json!({ "body": c.body, "shape": shape, "friction": c.friction })
            }).collect::<Vec<_>>(),
            "contacts": inv.contacts.iter().map(|c| serde_json::json!({
                "name": c.name,
                "bodies": c.bodies,
                "materials": c.materials,
                "friction": c.friction,
                "friction_range": c.friction_range.map(|(r, source)| serde_json::json!({ "min": r.lo, "max": r.hi, "source": source })),
                "normal_force_n": c.normal_force_n,
                "hertz_pressure_pa": c.hertz_pa.map(|(p, _)| p),
                "material_limit_pa": c.hertz_pa.map(|(_, l)| l),
            })).collect::<Vec<_>>(),
            "actuators": inv.actuators,
            "springs": inv.springs.iter().map(|s| serde_json::json!({ "name": s.name, "preload_n": s.preload_n, "stiffness_n_m": s.stiffness_n_m })).collect::<Vec<_>>(),
            "gear_ratios": inv.gear_ratios,
            "requested_gear_ratios": design.requested,
            "input_radii_m": design.input_radii_m,
            "input_radii_designed": design.designed,
            "delta_rad": inv.delta_rad,
            "speed_cap_m_s": inv.speed_cap_m_s,
            "spin_capped_bodies": inv.spin_capped_bodies,
            "support": inv.support.as_ref().map(|sup| serde_json::json!({
                "wheel_n": sup.wheel_n,
                "front_caster_n": { "min": sup.caster_n[0][0], "max": sup.caster_n[0][1] },
                "rear_caster_n": { "min": sup.caster_n[1][0], "max": sup.caster_n[1][1] },
            })),
        });
        return format!("{doc:#}\n");
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} bodies, {} joints ({} solver rows), {} colliders",
        inv.bodies.len(),
        inv.joints.len(),
        inv.joints.iter().map(|j| j.solver_rows).sum::<u32>(),
        inv.colliders.len()
    );
    let _ = writeln!(s, "actuators ({}):", inv.actuators.len());
    for a in &inv.actuators {
        let _ = writeln!(s, "  {a}");
    }
    let _ = writeln!(
        s,
        "contacts the mechanism relies on ({}):",
        inv.contacts.len()
    );
    for c in &inv.contacts {
        let range = c
            .friction_range
            .map_or_else(String::new, |(r, _)| format!(" (published {r})"));
        let hertz = c.hertz_pa.map_or_else(String::new, |(p, limit)| {
            format!(", Hertz {:.2} GPa (limit {:.1})", p / 1e9, limit / 1e9)
        });
        let _ = writeln!(
            s,
            "  {}: {} on {}, μ = {:.2}{range}; {:.0} N at rest{hertz}",
            c.name, c.materials[0], c.materials[1], c.friction, c.normal_force_n
        );
    }
    let _ = writeln!(s, "springs ({}), constant targets:", inv.springs.len());
    for sp in &inv.springs {
        let _ = writeln!(
            s,
            "  {}: {:.1} N, {} N/m",
            sp.name, sp.preload_n, sp.stiffness_n_m
        );
    }
    match &design.requested {
        Some(v) => {
            let _ = writeln!(
                s,
                "gear ratios a_2..a_n: requested {v:?} (arm.gear_ratios), realized by the \
                 geometry {:?}",
                inv.gear_ratios
            );
        }
        None => {
            let _ = writeln!(
                s,
                "gear ratios a_2..a_n from the geometry (arm.gear_ratios = \"geometry\"): {:?}",
                inv.gear_ratios
            );
        }
    }
    let how = if design.designed {
        "designed for the requested ratios"
    } else {
        "as physical.arm.input_radii_m gives them, or its defaults"
    };
    let _ = writeln!(
        s,
        "input wheel radii of gears 1..n-1 (m): {:?}, {how}",
        design.input_radii_m
    );
    let _ = writeln!(
        s,
        "Rapier's speed cap: {} m/s; bodies under its spin cap: {}",
        inv.speed_cap_m_s,
        inv.spin_capped_bodies.len()
    );
    if let Some(sup) = &inv.support {
        let _ = writeln!(
            s,
            "support, static with the chassis level, over a turn of joint 1: each drive wheel {:.0} N; front caster {:.0} to {:.0} N, rear caster {:.0} to {:.0} N{}",
            sup.wheel_n,
            sup.caster_n[0][0],
            sup.caster_n[0][1],
            sup.caster_n[1][0],
            sup.caster_n[1][1],
            if sup.least_caster_n() < 0.0 {
                " (a caster lifts: the chassis rocks as the arm swings)"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(s, "bodies:");
    for b in &inv.bodies {
        let mass = if b.fixed {
            "fixed".to_owned()
        } else {
            format!("{:.3} kg", b.mass_kg)
        };
        let _ = writeln!(s, "  {} ({mass})", b.name);
        for p in &b.solids {
            let dims: Vec<String> = p
                .dimensions_m
                .iter()
                .map(|(k, v)| format!("{} {:.4}", k.trim_end_matches("_m"), v))
                .collect();
            let _ = writeln!(
                s,
                "    {}: {} ({} m), {}, {} kg/m³: {:.3} kg",
                p.part,
                p.shape,
                dims.join(", "),
                p.material,
                p.density_kg_m3,
                p.mass_kg
            );
        }
    }
    s
}
