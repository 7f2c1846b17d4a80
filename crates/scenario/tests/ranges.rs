//! Every number of a scenario's non-physical sections has a physical range, and a value outside
//! it is refused with the field named, before anything is built. Without the ranges a value
//! such as `platform.controller.v_m_s = 1e300` was accepted and the run stopped at t ≈ 0 on a
//! non-finite command, far from the cause. Here a representative field of every section, a
//! vector element, a matrix entry, a path segment and the counts are set (as `--set` sets them)
//! to 1e300, to NaN and infinity, to a negative value where a sign is meaningless, and just past
//! their bounds; each must be refused with that exact dotted field in the message. Values on the
//! bounds must pass, and every scenario in `assets/scenarios/` must still build.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_scenario::{BUILTIN, Engines, ScenarioError, builtin, load_file, load_str};

/// A composite route for the platform (no built-in scenario has one compiled in).
const STADIUM: &str = include_str!("../../../assets/scenarios/stadium-route.toml");

/// Loads `scenario` (a built-in name, or `stadium-route`) with `sets` and builds it.
fn load_and_build(scenario: &str, sets: &[&str]) -> Result<(), ScenarioError> {
    let (name, text) = if scenario == "stadium-route" {
        ("<stadium-route>".to_owned(), STADIUM)
    } else {
        builtin(scenario).unwrap()
    };
    let sets: Vec<String> = sets.iter().map(|s| (*s).to_owned()).collect();
    load_str(&name, text, &sets)?
        .build(&name, Engines::Ideal)
        .map(|_| ())
}

/// Asserts that `field = value` on `scenario` is refused naming `field`; returns the message.
fn refused(scenario: &str, field: &str, value: &str) -> String {
    let set = format!("{field}={value}");
    let e = match load_and_build(scenario, &[&set]) {
        Ok(()) => panic!("{scenario}: `{set}` was accepted"),
        Err(e) => e,
    };
    let msg = e.to_string();
    match &e {
        // Out of range: refused by the build with the field, the value and the range.
        ScenarioError::Invalid { field: f, .. } => {
            assert_eq!(f, field, "{scenario}: `{set}`: {msg}");
        }
        // Not a finite number or not of the field's type: refused while loading, naming the
        // override and the field.
        ScenarioError::Override { .. } => {
            assert!(
                msg.contains(&format!("`{field}`")),
                "{scenario}: `{set}`: {msg}"
            );
        }
        other => panic!("{scenario}: `{set}`: unexpected error {other:?}"),
    }
    msg
}

/// The bad values every real field is tried with: absurd, not a number, infinite.
const ABSURD: [&str; 4] = ["1e300", "-1e300", "nan", "inf"];

#[test]
fn the_fields_of_the_issue_refuse_absurd_values() {
    for field in [
        "platform.controller.v_m_s",
        "arm.path.start_angle_rad",
        "arm.controller.singular_sigma_threshold",
    ] {
        for value in ABSURD {
            refused("paper-orientation", field, value);
        }
    }
    let msg = refused("paper-orientation", "platform.controller.v_m_s", "1e300");
    assert!(
        msg.contains("= 1e300") && msg.contains("[-100, 100] m/s"),
        "the message shows the value and the range: {msg}"
    );
    let msg = refused("paper-orientation", "arm.path.start_angle_rad", "1e300");
    assert!(msg.contains("[-4π, 4π] rad"), "{msg}");
    for value in ["0", "-1e-3", "1e-12", "1000"] {
        refused(
            "paper-orientation",
            "arm.controller.singular_sigma_threshold",
            value,
        );
    }
}

#[test]
fn one_field_of_every_section_refuses_values_outside_its_range() {
    // (scenario, field, values outside the range besides the absurd ones)
    let cases: &[(&str, &str, &[&str])] = &[
        ("paper-orientation", "simulation.duration_s", &["0", "-60"]),
        (
            "paper-orientation",
            "simulation.control_period_s",
            &["-0.001", "1e-7", "11"],
        ),
        (
            "paper-orientation",
            "ideal.rtol",
            &["0", "-1e-10", "1e-15", "2"],
        ),
        ("paper-orientation", "ideal.atol", &["0", "-1e-12", "2"]),
        ("paper-orientation", "limits.v_m_s", &["0", "-1.5", "101"]),
        (
            "bounded-orientation",
            "limits.u1_rad_s",
            &["0", "-3", "1001"],
        ),
        ("paper-orientation", "platform.initial.x_m", &["1e5"]),
        (
            "paper-orientation",
            "platform.initial.theta_rad",
            &["13", "-13"],
        ),
        ("paper-orientation", "platform.path.origin_m[1]", &["-1e5"]),
        ("paper-orientation", "platform.path.heading_rad", &["90"]),
        (
            "paper-orientation",
            "platform.controller.k2_per_m2",
            &["0", "-0.1"],
        ),
        (
            "paper-orientation",
            "platform.controller.k3_per_s",
            &["-1", "1e4"],
        ),
        ("paper-orientation", "arm.mount_m[1]", &["-0.1", "101"]),
        ("paper-orientation", "arm.mount_m[0]", &["-101"]),
        (
            "paper-orientation",
            "arm.gear_ratios[1]",
            &["0", "-2", "1e4"],
        ),
        ("paper-orientation", "arm.initial_joints_rad[1]", &["100"]),
        (
            "paper-orientation",
            "arm.path.radius_m",
            &["0", "-1", "1e-4", "101"],
        ),
        ("paper-orientation", "arm.path.center_m[0]", &["101"]),
        (
            "paper-orientation",
            "arm.controller.lambda_per_s[0][1]",
            &["1e4"],
        ),
        (
            "paper-no-orientation",
            "arm.controller.lambda_l_per_s",
            &["0", "-1"],
        ),
        (
            "paper-no-orientation",
            "arm.controller.v2_m_s",
            &["11", "-11"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.steer_gain",
            &["0", "-0.5", "2"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.tolerance_rad",
            &["0", "-1e-3"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.replan_sigma",
            &["-0.05"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.local_timeout_s",
            &["0", "-10"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.landing_l_m",
            &["0", "-0.02"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.follow_lambda_per_s",
            &["0", "-5"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.follow_replan_l_m",
            &["0"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.local_integral_per_s2",
            &["-1"],
        ),
        (
            "bounded-no-orientation",
            "arm.strategy.follow_integral_per_s2",
            &["-6"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.accel_max_rad_s2",
            &["0", "-5"],
        ),
        (
            "bounded-orientation",
            "arm.strategy.u_max_rad_s",
            &["0", "-3"],
        ),
        // Checked even where the paper's law does not use it (kind = "paper").
        ("paper-orientation", "arm.strategy.u_max_rad_s", &["2000"]),
        (
            "stadium-route",
            "platform.path.segments[0].length_m",
            &["0", "-20", "2e4"],
        ),
        (
            "stadium-route",
            "platform.path.segments[1].radius_m",
            &["0", "-6"],
        ),
        (
            "stadium-route",
            "platform.path.segments[1].angle_rad",
            &["20"],
        ),
        ("stadium-route", "platform.path.start_m[0]", &["2e4"]),
    ];
    for (scenario, field, values) in cases {
        for value in ABSURD.iter().chain(values.iter()) {
            refused(scenario, field, value);
        }
    }
}

#[test]
fn a_vector_element_is_named_with_its_index() {
    for value in ["1e300", "nan", "-0.1", "0", "1e-4", "101"] {
        refused("paper-orientation", "arm.link_lengths_m[2]", value);
    }
    let msg = refused("paper-orientation", "arm.link_lengths_m[2]", "-0.1");
    assert!(
        msg.contains("`arm.link_lengths_m[2]` = -0.1") && msg.contains("[0.001, 100] m"),
        "{msg}"
    );
}

#[test]
fn counts_are_bounded() {
    for value in ["0", "100001", "-1", "1e300", "1.5"] {
        refused("paper-orientation", "ideal.substeps", value);
    }
    let msg = refused("paper-orientation", "ideal.substeps", "0");
    assert!(msg.contains("[1, 100000]"), "{msg}");
    let links = format!("[{}]", vec!["0.1"; 65].join(", "));
    let msg = refused("paper-orientation", "arm.link_lengths_m", &links);
    assert!(
        msg.contains("65 links") && msg.contains("[2, 64] links"),
        "{msg}"
    );
    refused("paper-orientation", "arm.link_lengths_m", "[0.5]");
    let msg = refused("stadium-route", "platform.path.segments", "[]");
    assert!(msg.contains("[1, 10000] segments"), "{msg}");
}

#[test]
fn values_on_the_bounds_and_meaningful_signs_pass() {
    let ok = |scenario: &str, sets: &[&str]| {
        if let Err(e) = load_and_build(scenario, sets) {
            panic!("{scenario} with {sets:?}: {e}");
        }
    };
    // Standing still and reversing are meaningful.
    for v in ["0", "-1", "100", "-100"] {
        ok(
            "paper-orientation",
            &[&format!("platform.controller.v_m_s={v}")],
        );
    }
    ok(
        "paper-orientation",
        &["arm.path.start_angle_rad=12.566370614359172"],
    );
    ok(
        "paper-orientation",
        &["arm.path.start_angle_rad=-12.566370614359172"],
    );
    for sigma in ["1e-9", "100"] {
        ok(
            "paper-orientation",
            &[&format!("arm.controller.singular_sigma_threshold={sigma}")],
        );
    }
    ok("paper-orientation", &["ideal.substeps=100000"]);
    ok(
        "paper-orientation",
        &["ideal.mode=continuous", "ideal.rtol=1e-14", "ideal.atol=1"],
    );
    ok(
        "paper-orientation",
        &[
            "simulation.duration_s=1e-6",
            "simulation.control_period_s=1e-6",
        ],
    );
    ok(
        "paper-orientation",
        &["limits.u1_rad_s=1000", "limits.v_m_s=100"],
    );
    ok("paper-orientation", &["arm.mount_m=[-100, 0]"]);
    ok("paper-no-orientation", &["arm.controller.v2_m_s=-10"]);
    // Tiny gains (a test of the CLI uses 1e-4) and no integral action.
    ok(
        "paper-orientation",
        &[
            "platform.controller.k2_per_m2=1e-4",
            "platform.controller.k3_per_s=1e-4",
        ],
    );
    ok(
        "bounded-orientation",
        &[
            "arm.strategy.local_integral_per_s2=0",
            "arm.strategy.replan_sigma=0",
            "arm.strategy.steer_gain=1",
        ],
    );
}

#[test]
fn every_scenario_file_still_builds() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= BUILTIN.len(), "{files:?}");
    for path in &files {
        let s = load_file(path, &[]).unwrap_or_else(|e| panic!("{e}"));
        if let Err(e) = s.build(&path.display().to_string(), Engines::Both) {
            panic!("{e}");
        }
    }
    for (name, text) in BUILTIN {
        let s = load_str(name, text, &[]).unwrap_or_else(|e| panic!("{e}"));
        if let Err(e) = s.build(name, Engines::Both) {
            panic!("{e}");
        }
    }
}
