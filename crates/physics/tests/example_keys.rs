//! The examples' `--set KEY=VALUE` (`examples/scenario_keys`): the keys of a scenario's
//! `[physical]` section, applied to the default built-in scenario and checked as `dnmm check`
//! checks them: a mistyped key, a value out of its range and a key the example does not read
//! are errors that name the key (a silent fall-back to a default would run another experiment
//! than the one asked for), and the keys it does read arrive in the spec, the rest at their
//! defaults.

#![allow(missing_docs, clippy::unwrap_used)]

#[path = "../examples/scenario_keys/mod.rs"]
mod scenario_keys;

use dnmm_mechanism::{ArmSpec, PhysicalSpec, SolverSettings};
use scenario_keys::physical_spec;

const READ: [&str; 2] = ["physical.solver", "physical.arm"];

fn sets(keys: &[&str]) -> Vec<String> {
    keys.iter().map(|k| (*k).to_owned()).collect()
}

#[test]
fn a_mistyped_key_is_an_error_naming_it() {
    let e = physical_spec(&sets(&["physical.solver.substep=16"]), &READ).unwrap_err();
    assert!(e.contains("`physical.solver.substep`"), "{e}");
}

#[test]
fn a_value_out_of_its_range_is_an_error_naming_the_field() {
    let e = physical_spec(&sets(&["physical.solver.substeps=0"]), &READ).unwrap_err();
    assert!(e.contains("`physical.solver.substeps` = 0"), "{e}");
    let e = physical_spec(&sets(&["physical.solver.substeps=ten"]), &READ).unwrap_err();
    assert!(e.contains("`physical.solver.substeps`"), "{e}");
}

#[test]
fn a_key_the_example_does_not_read_is_refused_not_ignored() {
    for key in [
        "physical.platform.wheel_radius_m=0.2",
        "physical.gravity_m_s2=0",
        "arm.link_lengths_m[0]=0.5",
        // A prefix of a read section is not the section.
        "physical.solverx=1",
    ] {
        let e = physical_spec(&sets(&[key]), &READ).unwrap_err();
        let name = key.split_once('=').unwrap().0;
        assert!(e.contains(&format!("`{name}`")), "{key}: {e}");
    }
}

#[test]
fn the_keys_read_reach_the_spec_and_the_rest_stays_default() {
    let spec = physical_spec(
        &sets(&[
            "physical.solver.substeps=16",
            "physical.arm.gear_preload_n=300",
            "physical.arm.input_radii_m=[0.03, 0.02]",
        ]),
        &READ,
    )
    .unwrap();
    let d = PhysicalSpec::default();
    let expected = PhysicalSpec {
        solver: SolverSettings {
            substeps: 16,
            ..d.solver
        },
        arm: ArmSpec {
            gear_preload_n: 300.0,
            input_radii_m: vec![0.03, 0.02],
            ..d.arm.clone()
        },
        ..d
    };
    assert_eq!(spec, expected);
    assert_eq!(physical_spec(&[], &READ).unwrap(), PhysicalSpec::default());
}
