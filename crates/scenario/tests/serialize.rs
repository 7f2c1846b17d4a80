//! A parsed scenario written out (`Serialize`) reads back as the same scenario: the sweep's
//! fingerprint hashes that serialization, so a field it dropped or wrote under another key
//! would let two different sweeps share an identity. Every scenario in `assets/scenarios/`
//! goes through TOML and back; so does one with every optional and defaulted field of the
//! non-physical sections set, and one whose every number and switch is moved off its value
//! (which also holds each written key to the field it is read into).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_scenario::{BUILTIN, Scenario, load_str};
use toml::{Table, Value};

/// A composite route for the platform (no built-in scenario has one compiled in).
const STADIUM: &str = include_str!("../../../assets/scenarios/stadium-route.toml");

/// Every scenario file dnmm ships, as (name, text).
fn assets() -> Vec<(String, &'static str)> {
    BUILTIN
        .iter()
        .map(|(n, t)| ((*n).to_owned(), *t))
        .chain([("stadium-route".to_owned(), STADIUM)])
        .collect()
}

/// `scenario` written as TOML.
fn written(scenario: &Scenario) -> String {
    toml::to_string(scenario).unwrap()
}

/// `scenario` written as TOML and read back as a scenario file.
fn round_trip(name: &str, scenario: &Scenario) -> Scenario {
    let text = written(scenario);
    load_str(name, &text, &[]).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"))
}

#[test]
fn every_shipped_scenario_reads_back_as_itself() {
    for (name, text) in assets() {
        let scenario = load_str(&name, text, &[]).unwrap();
        assert_eq!(round_trip(&name, &scenario), scenario, "{name}");
    }
}

#[test]
fn the_optional_fields_survive_the_round_trip() {
    let (name, text) = dnmm_scenario::builtin("bounded-no-orientation").unwrap();
    let sets: Vec<String> = [
        "description=\"every optional field set\"",
        "ideal.mode=continuous",
        "ideal.substeps=3",
        "ideal.rtol=1e-9",
        "ideal.atol=1e-11",
        "limits.u1_rad_s=2.5",
        "limits.u2_rad_s=2.25",
        "limits.v_m_s=0.75",
        "limits.omega_rad_s=1.5",
        "limits.accel_m_s2=4.0",
        "limits.angular_accel_rad_s2=6.0",
        "arm.mount_m=[0.125, 1.5]",
        "arm.controller.lambda_per_s=[[2.0, 0.5], [0.5, 3.0]]",
        "arm.controller.lambda_l_per_s=1.75",
        "arm.controller.v2_m_s=-0.2",
        "arm.controller.singular_sigma_threshold=0.002",
        "arm.strategy.kind=steer-then-follow",
        "arm.strategy.u_max_rad_s=1.25",
        "arm.strategy.accel_max_rad_s2=30.0",
        "arm.strategy.steer_gain=0.03",
        "arm.strategy.tolerance_rad=0.002",
        "arm.strategy.replan_sigma=0.04",
        "arm.strategy.local_timeout_s=12.0",
        "arm.strategy.landing_l_m=0.02",
        "arm.strategy.follow_lambda_per_s=2.5",
        "arm.strategy.follow_replan_l_m=0.3",
        "arm.strategy.follow_integral_per_s2=5.0",
        "arm.strategy.local_integral_per_s2=6.0",
        "physical.gravity_m_s2=1.62",
        "physical.arm.input_radii_m=[0.011, 0.021, 0.022]",
        "physical.arm.balance_joints=false",
        "physical.solver.substeps=7",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let plain = load_str(&name, text, &[]).unwrap();
    let set = load_str(&name, text, &sets).unwrap();
    assert_ne!(set, plain);
    assert_eq!(set.limits.angular_accel_rad_s2, Some(6.0));
    assert_eq!(set.arm.strategy.accel_max_rad_s2, Some(30.0));
    assert_eq!(round_trip(&name, &set), set);
}

/// `value` with every float scaled and shifted, every integer one more and every boolean
/// flipped (strings are names of kinds and laws: kept).
fn moved(value: &Value) -> Value {
    match value {
        Value::Float(x) => Value::Float(x * 1.5 + 0.25),
        Value::Integer(n) => Value::Integer(n + 1),
        Value::Boolean(b) => Value::Boolean(!b),
        Value::Array(items) => Value::Array(items.iter().map(moved).collect()),
        Value::Table(table) => {
            Value::Table(table.iter().map(|(k, v)| (k.clone(), moved(v))).collect())
        }
        other => other.clone(),
    }
}

#[test]
fn every_written_key_is_read_into_the_field_it_came_from() {
    for (name, text) in assets() {
        let scenario = load_str(&name, text, &[]).unwrap();
        let table: Table = toml::from_str(&written(&scenario)).unwrap();
        let Value::Table(shifted) = moved(&Value::Table(table)) else {
            unreachable!("a table stays a table");
        };
        let read = load_str(&name, &toml::to_string(&shifted).unwrap(), &[]).unwrap();
        assert_ne!(read, scenario, "{name}");
        let rewritten: Table = toml::from_str(&written(&read)).unwrap();
        assert_eq!(rewritten, shifted, "{name}");
    }
}
