//! The examples' `--set KEY=VALUE`: the keys of a scenario's `[physical]` section, applied to
//! the default built-in scenario and checked as `dnmm check --engine physical` checks them, so
//! a mistyped key or a value out of its range is an error that names the field. Each example
//! reads only some of the section: a key outside what it reads is refused too, not ignored.

use dnmm_mechanism::PhysicalSpec;
use dnmm_scenario::{Engines, GearRatios, Override, RatioSource};

/// The `[physical]` section of the default built-in scenario with `sets` applied, each key
/// under one of `read` (dotted prefixes such as `physical.solver`), its input wheels as written
/// (the scenario's `arm.gear_ratios` taken as `"geometry"`).
///
/// # Errors
/// A key outside `read`, or anything the scenario refuses (unknown field, wrong type, value out
/// of its range), as the scenario words it.
pub fn physical_spec(sets: &[String], read: &[&str]) -> Result<PhysicalSpec, String> {
    let Some((name, text)) = dnmm_scenario::BUILTIN.first() else {
        return Err("no built-in scenario".to_owned());
    };
    let file = format!("<built-in {name}>");
    for arg in sets {
        let key = Override::parse(arg, &file)
            .map_err(|e| e.to_string())?
            .dotted();
        if !read.iter().any(|prefix| under(&key, prefix)) {
            return Err(format!(
                "--set {arg}: this example does not read `{key}` (it reads {})",
                read.join(", ")
            ));
        }
    }
    let mut scenario = dnmm_scenario::load_str(&file, text, sets).map_err(|e| e.to_string())?;
    // The stand's arm is `[physical.arm]` as written, not gears designed for the scenario's
    // listed ratios: the examples measure the mechanism the tests measure.
    scenario.arm.gear_ratios = GearRatios::From(RatioSource::Geometry);
    let built = scenario
        .build(&file, Engines::Physical)
        .map_err(|e| e.to_string())?;
    Ok(built.robot.spec().clone())
}

/// Whether the dotted `key` is `prefix` or lies under it.
fn under(key: &str, prefix: &str) -> bool {
    key.strip_prefix(prefix)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
}
