//! The physical engine behind the command line: exactly four actuators read from the scene
//! (two platform wheels, joint 1, the first gear's input wheel; every other joint passive and
//! every spring a constant target), bit-identical reruns, the inventory a user can inspect,
//! the divergence guard keeping what was written, a collision of the arm with the chassis or the
//! ground stopping the run with the parts named, bad `[physical]` values rejected with
//! the file, field and value, a warning when gravity is too weak for the wheels to grip, and
//! listed gear ratios as the robot's own: its input wheels designed for them, a request no
//! ball-gear arm realizes refused with the range it does, given wheels that contradict the
//! list refused naming both.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{dnmm, stderr};

#[test]
fn the_scene_has_exactly_four_actuators() {
    let out = dnmm(&["inspect", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "bodies",
        "joints",
        "actuators",
        "springs",
        "gear_ratios",
        "contacts",
        "colliders",
    ] {
        assert!(doc.get(key).is_some(), "inventory lacks `{key}`");
    }
    // No solver clamp below the guard: Rapier's speed cap is ten times its 50 m/s, and no body
    // is under Rapier's spin cap.
    let cap = doc["speed_cap_m_s"].as_f64().unwrap();
    assert!((cap - 500.0).abs() < 1e-3, "speed cap {cap} m/s");
    assert_eq!(doc["spin_capped_bodies"].as_array().map(Vec::len), Some(0));
    let actuators = doc["actuators"].as_array().unwrap();
    assert_eq!(actuators.len(), 4, "{actuators:?}");
    let text = serde_json::to_string(actuators).unwrap();
    for part in ["left wheel", "right wheel", "link 1", "gear 1 input wheel"] {
        assert!(text.contains(part), "{text}");
    }
    let ratios: Vec<f64> = doc["gear_ratios"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(ratios.len(), 2);
    assert!(
        ratios.iter().all(|a| *a > 0.0),
        "a_i > 0 from the geometry: {ratios:?}"
    );
    // A 4-link arm has one more gear, and still four actuators.
    let out = dnmm(&[
        "inspect",
        "--json",
        "--set",
        "arm.link_lengths_m=[0.5, 0.5, 0.4, 0.2]",
        "--set",
        "arm.gear_ratios=[1.0, 1.0, 1.0]",
        "--set",
        "arm.initial_joints_rad=[0.3, 0.5, -0.5, 0.2]",
        "--set",
        "arm.path.center_m=[0.9, 0.6]",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["actuators"].as_array().unwrap().len(), 4);
    assert_eq!(doc["gear_ratios"].as_array().unwrap().len(), 3);
}

#[test]
fn every_part_is_a_shape_of_a_named_material_and_every_contact_grips_within_its_published_range() {
    let out = dnmm(&["inspect", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for body in doc["bodies"].as_array().unwrap() {
        let name = body["name"].as_str().unwrap();
        if body["fixed"].as_bool().unwrap() {
            continue;
        }
        let solids = body["solids"].as_array().unwrap();
        assert!(!solids.is_empty(), "{name} has no parts");
        let mut sum = 0.0;
        for p in solids {
            assert!(p["shape"]["kind"].is_string(), "{name}: {p}");
            assert!(!p["material"].as_str().unwrap().is_empty(), "{name}: {p}");
            let rho = p["density_kg_m3"].as_f64().unwrap();
            assert!((1000.0..=8000.0).contains(&rho), "{name}: {p}");
            sum += p["mass_kg"].as_f64().unwrap();
        }
        // The scene holds the parts' own mass.
        let mass = body["mass_kg"].as_f64().unwrap();
        assert!(
            (mass - sum).abs() <= 1e-5 * sum,
            "{name}: {mass} kg vs parts {sum} kg"
        );
    }
    let contacts = doc["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 13);
    for c in contacts {
        let name = c["name"].as_str().unwrap();
        let mu = c["friction"].as_f64().unwrap();
        let range = &c["friction_range"];
        let (lo, hi) = (
            range["min"].as_f64().unwrap(),
            range["max"].as_f64().unwrap(),
        );
        assert!(
            mu >= lo - 1e-6 && mu <= hi + 1e-6,
            "{name}: μ = {mu} outside [{lo}, {hi}]"
        );
        if let Some(p) = c["hertz_pressure_pa"].as_f64() {
            let limit = c["material_limit_pa"].as_f64().unwrap();
            assert!(p < limit, "{name}: {p} Pa at rest, limit {limit} Pa");
        }
    }
    // A friction coefficient no dry steel has is refused.
    let out = dnmm(&["inspect", "--set", "physical.arm.friction=2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("published range"), "{}", stderr(&out));
}

#[test]
fn physical_runs_are_bit_identical_and_write_the_csv_contract() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str| {
        let path = dir.path().join(name);
        let out = dnmm(&[
            "run",
            "--engine",
            "both",
            "--headless",
            "--duration",
            "1",
            "--csv",
            path.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        std::fs::read(path).unwrap()
    };
    let (a, b) = (run("a.csv"), run("b.csv"));
    assert!(a == b, "two runs of the same scenario differ");
    let text = String::from_utf8(a).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..23], "engine,t,x,y,theta,l,theta_err,s,q1,q2,q3,ee_x,ee_z,ee_x_err,ee_z_err,l_m,theta_m_err,s_m,u1,u2,v,omega,det_k".split(',').collect::<Vec<_>>().as_slice());
    for extra in [
        "roll",
        "pitch",
        "lateral_slip",
        "wheel_left_force",
        "caster_rear_force",
        "gear_1_ball_input_wheel_force",
        "gear1_ratio_error",
    ] {
        assert!(
            header.contains(&extra),
            "missing diagnostic column {extra}: {header:?}"
        );
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 1001);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert_eq!(rows.iter().filter(|r| r[0] == "physical").count(), 1001);
    // The ideal engine has no physical diagnostics: its extra cells are empty.
    let ideal = rows.iter().find(|r| r[0] == "ideal").unwrap();
    assert!(ideal[23..].iter().all(|c| c.is_empty()));
    let physical = rows.iter().find(|r| r[0] == "physical").unwrap();
    assert!(physical[23..].iter().all(|c| c.parse::<f64>().is_ok()));
}

#[test]
fn a_weightless_physical_run_warns_that_the_wheels_cannot_grip() {
    let run = |g: &str| {
        let out = dnmm(&[
            "run",
            "--engine",
            "physical",
            "--headless",
            "--duration",
            "0.01",
            "--quiet",
            "--set",
            &format!("physical.gravity_m_s2={g}"),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        stderr(&out)
    };
    let weightless = run("0");
    assert!(
        weightless.contains("warning: physical.gravity_m_s2 = 0"),
        "{weightless}"
    );
    assert!(!run("9.81").contains("gravity_m_s2"));
}

/// A physical run with `sets` that must stop with exit code 1: its message and the number of
/// CSV rows it kept.
fn stopped_physical_run(sets: &[&str]) -> (String, usize) {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let mut args = vec![
        "run",
        "--engine",
        "physical",
        "--csv",
        csv.to_str().unwrap(),
    ];
    for set in sets {
        args.extend(["--set", set]);
    }
    let out = dnmm(&args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{sets:?}: {err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    (err, text.lines().count() - 1)
}

#[test]
fn the_divergence_guard_stops_the_run_and_keeps_the_csv() {
    // Parts of the arm swing at up to 2 m/s and the gear balls spin at up to 31 rad/s while the
    // platform turns onto its path: bounds well below those trip the guard (Rapier's caps lie
    // above it, or are lifted) after some rows have been written.
    for (bound, report) in [
        ("physical.guard.max_speed_m_s=1", "moves at"),
        ("physical.guard.max_spin_rad_s=10", "spins at"),
    ] {
        let (err, rows) = stopped_physical_run(&[bound]);
        assert!(
            err.contains("diverged") && err.contains(report),
            "{bound}: {err}"
        );
        assert!((2..60_001).contains(&rows), "{bound}: {rows} rows kept");
    }
}

#[test]
fn an_arm_driven_into_the_chassis_or_the_ground_stops_with_the_parts_named() {
    // The arm's base on the chassis (no mast), link 1 starting 1.2 rad below the horizontal:
    // its tube reaches through the chassis top to the floor.
    let (err, rows) = stopped_physical_run(&[
        "arm.mount_m=[0.0, 0.3]",
        "arm.initial_joints_rad=[-1.2, 0.6732, -1.0471975511965976]",
    ]);
    assert!(err.contains("collision at t ="), "{err}");
    assert!(
        err.contains("link") && (err.contains("the chassis") || err.contains("the ground")),
        "{err}"
    );
    assert!(rows >= 1, "the CSV keeps the rows up to the collision");
}

#[test]
fn bad_physical_values_are_rejected() {
    let cases: [(&str, &[&str]); 4] = [
        (
            "physical.arm.ball_radius_m=0",
            &["physical.arm.ball_radius_m", "0"],
        ),
        (
            "physical.arm.gear_preload_n=-5",
            &["physical.arm.gear_preload_n", "-5"],
        ),
        (
            "physical.arm.cosine_radius_m=0.4",
            &["physical.arm.cosine_radius_m", "cannot reach"],
        ),
        (
            "physical.solver.dt_s=0.0007",
            &["physical.solver.dt_s", "whole number"],
        ),
    ];
    for (set, fragments) in cases {
        for cmd in [
            &["run", "--engine", "physical", "--set", set][..],
            &["inspect", "--set", set][..],
        ] {
            let out = dnmm(cmd);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{cmd:?}: {err}");
            assert!(!err.contains("panicked"), "{err}");
            for f in fragments {
                assert!(err.contains(f), "{cmd:?}: `{f}` missing in {err}");
            }
        }
    }
    let out = dnmm(&[
        "run",
        "--set",
        "physical.arm.wheel_count=3",
        "--engine",
        "physical",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("wheel_count"));
}

#[test]
fn run_alone_drives_both_engines_like_dnmm_alone() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("both.csv");
    let out = dnmm(&["run", "--duration", "0.02", "--csv", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&csv).unwrap();
    let engines: std::collections::BTreeSet<&str> = text
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next())
        .collect();
    assert_eq!(
        engines.into_iter().collect::<Vec<_>>(),
        ["ideal", "physical"]
    );
}

#[test]
fn listed_gear_ratios_are_the_robot_s_on_every_engine() {
    // The paper scenario lists a = (1, 2): the physical gears are designed for them, so
    // nothing is left to warn about, and inspect shows the request, the realized ratios and
    // the input wheels chosen.
    let out = dnmm(&["check"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
    let out = dnmm(&["inspect"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        text.contains("requested [1.0, 2.0] (arm.gear_ratios)"),
        "{text}"
    );
    assert!(text.contains("designed for the requested ratios"), "{text}");
    // The bounded scenarios say "geometry": the radii as [physical] gives them.
    let out = dnmm(&["inspect", "--scenario", "bounded-orientation"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.contains("arm.gear_ratios = \"geometry\""), "{text}");
    // A word other than "geometry" is refused with the field named.
    let out = dnmm(&["check", "--set", "arm.gear_ratios=\"fitted\""]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("gear_ratios"), "{}", stderr(&out));
}

#[test]
fn gear_ratios_no_ball_gear_arm_realizes_are_refused_with_the_range_it_does() {
    for (set, field) in [
        ("arm.gear_ratios=[100.0, 2.0]", "arm.gear_ratios[0]"),
        ("arm.gear_ratios=[1.0, 0.5]", "arm.gear_ratios[1]"),
    ] {
        let out = dnmm(&["check", "--set", set]);
        assert_eq!(out.status.code(), Some(2), "{set}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains(field) && err.contains("realizes a_"), "{err}");
        assert!(err.contains("<built-in paper-orientation>"), "{err}");
    }
    // On the ideal engine alone they run as listed, with a warning that says why the
    // physical one would not.
    let out = dnmm(&[
        "run",
        "--engine",
        "ideal",
        "--duration",
        "0.01",
        "--quiet",
        "--set",
        "arm.gear_ratios=[100.0, 2.0]",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("warning: arm.gear_ratios = [100.0, 2.0]"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn input_wheels_given_with_ratios_they_do_not_realize_are_an_error_naming_both() {
    let out = dnmm(&["check", "--set", "physical.arm.input_radii_m=[0.01, 0.02]"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("physical.arm.input_radii_m") && err.contains("arm.gear_ratios = [1.0, 2.0]"),
        "{err}"
    );
    assert!(err.contains("0.3207923379"), "{err}");
    // The wheels the design chose realize the list: given back explicitly, they are accepted.
    let out = dnmm(&[
        "check",
        "--set",
        "arm.gear_ratios=[0.32079233792922185, 0.6415846758584443]",
        "--set",
        "physical.arm.input_radii_m=[0.01, 0.02]",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
}
