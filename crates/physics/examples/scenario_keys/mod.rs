//! The examples' `--set KEY=VALUE`: the keys of a scenario's `[physical]` section, applied to
//! the default built-in scenario and checked as `dnmm check --engine physical` checks them, so
//! a mistyped key or a value out of its range is an error that names the field. Each example
//! reads only some of the section: a key outside what it reads is refused too, not ignored.

use dnmm_mechanism::PhysicalSpec;
use dnmm_scenario::{Engines, Override};

/// The `[physical]` section of the default built-in scenario with `sets` applied, each key
/// under one of `read` (dotted prefixes such as `physical.solver`).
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
    let scenario = dnmm_scenario::load_str(&file, text, sets).map_err(|e| e.to_string())?;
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
