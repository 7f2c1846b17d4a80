//! The sweep's plan: the `--set` axes parsed, every run's overrides in run order (a grid, or
//! seeded draws), and the sweep's identity (its fingerprint, which `merge` checks parts
//! against).

use crate::args::{EngineChoice, SweepArgs};
use crate::exit::{Failure, input, runtime};
use anyhow::Context as _;
use dnmm_scenario::Scenario;
use dnmm_sim::Draws;
use std::process::ExitCode;

/// The values one key takes.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Values {
    List(Vec<String>),
    Range { lo: f64, hi: f64 },
}

/// One `--set` flag, parsed.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Axis {
    pub(super) key: String,
    pub(super) values: Values,
}

/// Splits at commas outside brackets, braces and quotes (a value may be an array or table).
fn split_top_level(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in s.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(std::mem::take(&mut cur).trim().to_owned());
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_owned());
    out
}

/// One `--set KEY=V1,V2,…` or `KEY=LO..HI` (a range only with `random`, i.e. `--draws`).
pub(super) fn parse_axis(arg: &str, random: bool) -> Result<Axis, Failure> {
    let bad = |why: &str| input(anyhow::anyhow!("--set {arg}: {why}"));
    let (key, values) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=V1,V2,… or KEY=LO..HI"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(bad("the key is empty"));
    }
    let values = values.trim();
    if let Some((lo, hi)) = values.split_once("..")
        && !values.starts_with('[')
        && !values.starts_with('"')
    {
        let num = |v: &str| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(&format!("`{}` is not a finite number", v.trim())))
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        if !random {
            return Err(bad("a range LO..HI is drawn from: it needs --draws N"));
        }
        if lo > hi {
            return Err(bad(&format!("the range is empty ({lo} > {hi})")));
        }
        if !(hi - lo).is_finite() {
            return Err(bad(&format!("the range's span {hi} − {lo} overflows")));
        }
        return Ok(Axis {
            key: key.to_owned(),
            values: Values::Range { lo, hi },
        });
    }
    let list = split_top_level(values);
    if list.iter().any(String::is_empty) {
        return Err(bad("an empty value in the list"));
    }
    Ok(Axis {
        key: key.to_owned(),
        values: Values::List(list),
    })
}

/// Every run's overrides (key, value), in run order. Draw k takes stream k of the generator
/// seeded with `seed`, so that it does not depend on how many runs are drawn.
pub(super) fn plan(axes: &[Axis], draws: Option<u64>, seed: u64) -> Vec<Vec<(String, String)>> {
    match draws {
        Some(n) => (0..n)
            .map(|k| {
                let mut rng = Draws::stream(seed, k);
                axes.iter()
                    .map(|a| {
                        let v = match &a.values {
                            Values::Range { lo, hi } => format!("{:?}", rng.uniform(*lo, *hi)),
                            Values::List(l) => l[rng.index(l.len())].clone(),
                        };
                        (a.key.clone(), v)
                    })
                    .collect()
            })
            .collect(),
        None => {
            let mut runs = vec![Vec::new()];
            for a in axes {
                let Values::List(list) = &a.values else {
                    continue;
                };
                runs = runs
                    .into_iter()
                    .flat_map(|run: Vec<(String, String)>| {
                        list.iter().map(move |v| {
                            let mut r = run.clone();
                            r.push((a.key.clone(), v.clone()));
                            r
                        })
                    })
                    .collect();
            }
            runs
        }
    }
}

/// Which sweep a row belongs to.
pub(super) struct Identity {
    /// A hash of everything that decides the rows (see [`fingerprint`]).
    pub(super) fingerprint: String,
    /// Runs in the whole sweep, every shard together.
    pub(super) runs: usize,
}

/// FNV-1a, 64 bits: stable across platforms and compiler versions, unlike `std`'s hasher, so
/// that parts written on different machines agree.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The engine choice by its command-line name.
fn engine_name(engine: EngineChoice) -> &'static str {
    match engine {
        EngineChoice::Ideal => "ideal",
        EngineChoice::Physical => "physical",
        EngineChoice::Both => "both",
    }
}

/// `value` with the keys of every object in sorted order: serde_json keeps them sorted, or,
/// should a dependency turn on its `preserve_order`, as written (a struct's in declaration
/// order, which a reordering of Rust fields would change); either way these bytes.
fn sorted(value: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match value {
        Value::Object(map) => {
            let mut entries: Vec<(String, Value)> =
                map.into_iter().map(|(k, v)| (k, sorted(v))).collect();
            entries.sort_by(|a, b| a.0.cmp(&b.0));
            Value::Object(entries.into_iter().collect())
        }
        Value::Array(items) => Value::Array(items.into_iter().map(sorted).collect()),
        other => other,
    }
}

/// What the fingerprint hashes, as one JSON document with its keys sorted: dnmm's version, the
/// scenario as parsed (its values under the file's own keys, `--duration` applied: not its
/// text, so that comments and layout do not count, nor its path, so that a copy on another
/// machine matches) and every argument that decides the runs, as parsed, under names chosen
/// here (not Rust's field or variant names, which a rename would change; `a=1, 2` and `a=1,2`
/// are one sweep; the seed only counts with `--draws`).
fn identity_document(
    args: &SweepArgs,
    axes: &[Axis],
    scenario: &Scenario,
) -> Result<String, serde_json::Error> {
    let axes: Vec<serde_json::Value> = axes
        .iter()
        .map(|a| match &a.values {
            Values::List(list) => serde_json::json!({ "key": a.key, "values": list }),
            Values::Range { lo, hi } => serde_json::json!({ "key": a.key, "range": [lo, hi] }),
        })
        .collect();
    let draws = args
        .draws
        .map(|n| serde_json::json!({ "count": n, "seed": args.seed }));
    let document = serde_json::json!({
        "axes": axes,
        "dnmm": env!("CARGO_PKG_VERSION"),
        "draws": draws,
        "duration_s": args.duration,
        "engine": engine_name(args.engine),
        "scenario": serde_json::to_value(scenario)?,
    });
    Ok(sorted(document).to_string())
}

/// The sweep's fingerprint: [`fnv1a`] of [`identity_document`], 16 hex digits.
pub(super) fn fingerprint(
    args: &SweepArgs,
    axes: &[Axis],
    scenario: &Scenario,
) -> Result<String, Failure> {
    let document = identity_document(args, axes, scenario)
        .context("the scenario cannot be written out for the sweep's fingerprint")
        .map_err(runtime)?;
    Ok(format!("{:016x}", fnv1a(document.as_bytes())))
}

/// Prints the plan as one JSON object.
pub(super) fn print_plan(
    sweep: &Identity,
    axes: &[Axis],
    runs: &[Vec<(String, String)>],
    todo: &[usize],
) -> ExitCode {
    let plan = serde_json::json!({
        "sweep": sweep.fingerprint,
        "runs": sweep.runs,
        "keys": axes.iter().map(|a| a.key.as_str()).collect::<Vec<_>>(),
        "planned": todo
            .iter()
            .map(|&k| serde_json::json!({
                "run": k,
                "values": runs[k].iter().map(|(_, v)| v.as_str()).collect::<Vec<_>>(),
            }))
            .collect::<Vec<_>>(),
    });
    println!("{plan}");
    ExitCode::SUCCESS
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn lists_split_outside_brackets() {
        assert_eq!(
            split_top_level("[0, 1], [2,3] ,4"),
            vec!["[0, 1]", "[2,3]", "4"]
        );
        assert_eq!(split_top_level("\"a,b\",c"), vec!["\"a,b\"", "c"]);
    }

    #[test]
    fn a_grid_is_every_combination_in_order() {
        let axes = vec![
            parse_axis("a=1,2", false).unwrap(),
            parse_axis("b=x,y,z", false).unwrap(),
        ];
        let runs = plan(&axes, None, 0);
        assert_eq!(runs.len(), 6);
        assert_eq!(
            runs[0],
            vec![("a".into(), "1".into()), ("b".into(), "x".into())]
        );
        assert_eq!(
            runs[5],
            vec![("a".into(), "2".into()), ("b".into(), "z".into())]
        );
    }

    #[test]
    fn draws_are_seeded_and_inside_their_range() {
        let axes = vec![
            parse_axis("q=-3.0..3.0", true).unwrap(),
            parse_axis("k=a,b,c", true).unwrap(),
        ];
        let a = plan(&axes, Some(50), 7);
        assert_eq!(a, plan(&axes, Some(50), 7));
        assert_ne!(a, plan(&axes, Some(50), 8));
        // Draw k does not depend on how many are drawn.
        assert_eq!(a[..10], plan(&axes, Some(10), 7)[..]);
        for run in &a {
            let v: f64 = run[0].1.parse().unwrap();
            assert!((-3.0..=3.0).contains(&v));
            assert!(["a", "b", "c"].contains(&run[1].1.as_str()));
        }
    }

    #[test]
    fn bad_flags_are_refused() {
        assert!(parse_axis("novalue", false).is_err());
        assert!(parse_axis("a=0..1", false).is_err());
        assert!(parse_axis("a=1..0", true).is_err());
        assert!(parse_axis("a=1,,2", false).is_err());
        // Each end is finite, the span is not: the draws would be ±inf.
        assert!(parse_axis("a=-1e308..1e308", true).is_err());
    }

    /// A scenario, and the same one laid out otherwise: other comments, spacing, key order and
    /// table style, numbers spelt otherwise, a default written out.
    const SCENARIO: &str = r#"name = "t"
[simulation]
duration_s = 2.0
control_period_s = 0.001
[platform]
initial = { x_m = 0.0, y_m = 2.0, theta_rad = 0.5 }
path = { kind = "line", origin_m = [0.0, 0.0], heading_rad = 0.25 }
controller = { v_m_s = 1.0, k2_per_m2 = 0.1, k3_per_s = 1.0 }
[arm]
link_lengths_m = [0.65, 0.65]
gear_ratios = [1.0]
initial_joints_rad = [0.0, 0.5]
path = { kind = "circle", center_m = [1.0, 0.6], radius_m = 0.25, direction = "clockwise" }
controller = { law = "orientation" }
"#;
    const RESPELT: &str = r#"# The same scenario.
name   =   "t"    # its name

[arm]
gear_ratios = [ 1.0 ]
link_lengths_m = [0.650, 0.65]
initial_joints_rad = [0.0, 5e-1]
mount_m = [0.0, 1.7]   # the default
[arm.controller]
law = "orientation"
[arm.path]
kind = "circle"
direction = "clockwise"
radius_m = 0.25
center_m = [1.0, 0.6]

[platform.controller]
k3_per_s = 1.0
k2_per_m2 = 0.1
v_m_s = 1.0
[platform.initial]
theta_rad = 0.5
y_m = 2.0
x_m = 0.0
[platform.path]
heading_rad = 0.25
origin_m = [0.0, 0.0]
kind = "line"

[simulation]
control_period_s = 1e-3
duration_s = 2.00
"#;

    /// The fingerprint hashes the parsed values under the file's names (and names of its own
    /// for the flags), so that renaming a Rust field or variant, or editing a comment, leaves
    /// every sweep's identity alone, and a changed value changes it.
    #[test]
    fn the_fingerprint_hashes_the_values_not_rust_names() {
        use clap::Parser as _;
        let cli = crate::args::Cli::try_parse_from([
            "dnmm",
            "sweep",
            "--plan",
            "--engine",
            "ideal",
            "--draws",
            "3",
            "--seed",
            "5",
            "--duration",
            "2",
            "--set",
            "a=1, 2",
            "--set",
            "b=0..1",
        ])
        .unwrap();
        let Some(crate::args::Command::Sweep(args)) = cli.command else {
            panic!("not a sweep");
        };
        let axes: Vec<Axis> = args
            .sets
            .iter()
            .map(|s| parse_axis(s, true).unwrap())
            .collect();
        // As the sweep loads its scenario: `--duration` applied, no run's overrides.
        let base = crate::args::ScenarioArgs {
            scenario: None,
            overrides: Vec::new(),
            duration: args.duration,
        };
        let load = |text: &str| base.load_text("t.toml", text).unwrap();
        let of = |text: &str| fingerprint(&args, &axes, &load(text)).unwrap();
        let document = identity_document(&args, &axes, &load(SCENARIO)).unwrap();
        assert_eq!(of(SCENARIO), format!("{:016x}", fnv1a(document.as_bytes())));
        let mut v: serde_json::Value = serde_json::from_str(&document).unwrap();
        assert_eq!(v["dnmm"], env!("CARGO_PKG_VERSION"));
        assert_eq!(
            v["axes"],
            serde_json::json!([
                { "key": "a", "values": ["1", "2"] },
                { "key": "b", "range": [0.0, 1.0] },
            ])
        );
        assert_eq!(v["draws"], serde_json::json!({ "count": 3, "seed": 5 }));
        assert_eq!(
            (&v["duration_s"], &v["engine"]),
            (&2.0.into(), &"ideal".into())
        );
        // The scenario under the file's keys, defaults and all.
        let scenario = &v["scenario"];
        assert_eq!(scenario["arm"]["path"]["kind"], "circle");
        assert_eq!(scenario["arm"]["path"]["direction"], "clockwise");
        assert_eq!(scenario["arm"]["strategy"]["kind"], "paper");
        assert_eq!(scenario["arm"]["strategy"]["steer_gain"], 0.5);
        assert_eq!(scenario["physical"]["solver"]["dt_s"], 1e-3);
        // Computed once, pinned with the version left out: a change here changes the identity
        // of every sweep (a key, a default or the document), which its commit must say.
        v["dnmm"] = "-".into();
        assert_eq!(
            format!("{:016x}", fnv1a(v.to_string().as_bytes())),
            "591f6c563171786b"
        );
        assert_eq!(of(SCENARIO), of(RESPELT), "comments and layout");
        assert_ne!(
            of(SCENARIO),
            of(&SCENARIO.replace("radius_m = 0.25", "radius_m = 0.3")),
            "a value"
        );
    }
}
