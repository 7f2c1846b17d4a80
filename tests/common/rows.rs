//! A run's CSV read back per engine (`Rows`), and the check of every arm contact's peak Hertz
//! pressure against its material's limit, shared by the closed-loop and gear-design tests.

use super::finite::{cell, finite, max_abs, positive};
use super::{dnmm, stderr};
use dnmm_physics::engine::column_stem;

/// Rows of one engine: column name → values (an empty or unparsable cell is NaN).
pub struct Rows {
    /// The scenario and the engine, for messages.
    pub label: String,
    /// Column names.
    pub header: Vec<String>,
    /// One vector per tick, in the header's order.
    pub rows: Vec<Vec<f64>>,
}

impl Rows {
    /// Every value of the column, each finite (else the check that reads it fails).
    pub fn col(&self, name: &str) -> Vec<f64> {
        let i = self.header.iter().position(|h| h == name).unwrap();
        let values: Vec<f64> = self.rows.iter().map(|r| r[i]).collect();
        finite(&format!("{} {name}", self.label), &values)
            .unwrap()
            .to_vec()
    }
    /// The column's last value, finite.
    pub fn last(&self, name: &str) -> f64 {
        *self.col(name).last().unwrap()
    }
}

/// Runs `scenario` on both engines with the extra arguments `args` (`--duration`, `--set`) and
/// returns the ideal rows and the physical rows of its CSV.
pub fn run(scenario: &str, args: &[&str]) -> (Rows, Rows) {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let mut all = vec![
        "run",
        "--scenario",
        scenario,
        "--engine",
        "both",
        "--csv",
        csv.to_str().unwrap(),
        "--quiet",
    ];
    all.extend_from_slice(args);
    let out = dnmm(&all);
    assert!(out.status.success(), "{scenario}: {}", stderr(&out));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut by_engine = [Vec::new(), Vec::new()];
    for l in lines {
        let mut fields = l.split(',');
        let engine = fields.next().unwrap();
        let values: Vec<f64> = std::iter::once(f64::NAN).chain(fields.map(cell)).collect();
        by_engine[usize::from(engine == "physical")].push(values);
    }
    let [ideal, physical] = by_engine;
    (
        Rows {
            label: format!("{scenario} ideal"),
            header: header.clone(),
            rows: ideal,
        },
        Rows {
            label: format!("{scenario} physical"),
            header,
            rows: physical,
        },
    )
}

/// The peak Hertz pressure of every arm contact over the run, against its material's limit.
/// `sets` are the run's `--set` arguments (`["--set", "key=value", …]`), so the inventory is
/// that of the robot which ran.
pub fn check_contact_pressures(scenario: &str, sets: &[&str], physical: &Rows) {
    let mut args = vec!["inspect", "--json", "--scenario", scenario];
    args.extend_from_slice(sets);
    let out = dnmm(&args);
    assert!(out.status.success(), "{scenario}: {}", stderr(&out));
    let inventory: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut checked = 0;
    for c in inventory["contacts"].as_array().unwrap() {
        // The contacts with the floor have no Hertz pressure.
        let (Some(rest_pa), Some(limit_pa)) = (
            c["hertz_pressure_pa"].as_f64(),
            c["material_limit_pa"].as_f64(),
        ) else {
            continue;
        };
        let column = format!("{}_force", column_stem(c["name"].as_str().unwrap()));
        let what = |q: &str| format!("{scenario}: {column} {q}");
        let rest_pa = positive(&what("pressure at rest"), rest_pa).unwrap();
        let limit_pa = positive(&what("material limit"), limit_pa).unwrap();
        let rest_n = positive(
            &what("force at rest"),
            c["normal_force_n"].as_f64().unwrap_or(f64::NAN),
        )
        .unwrap();
        let peak_n = positive(
            &what("peak force"),
            max_abs(&column, &physical.col(&column)).unwrap(),
        )
        .unwrap();
        let peak_pa = positive(&what("peak pressure"), rest_pa * (peak_n / rest_n).cbrt()).unwrap();
        // The run starts at the rest the inventory reports: a peak below it is a column that
        // does not read the contact.
        assert!(
            peak_n >= 0.99 * rest_n,
            "{scenario}: {column} peaks at {peak_n} N, below its {rest_n} N at rest"
        );
        eprintln!(
            "{scenario}, physical: {column} peak {peak_n:.0} N (at rest {rest_n:.0} N): {:.2} GPa, limit {:.1} GPa ({:.0} % of it)",
            peak_pa / 1e9,
            limit_pa / 1e9,
            100.0 * peak_pa / limit_pa
        );
        assert!(
            peak_pa < limit_pa,
            "{scenario}: {column} at {peak_n} N presses {peak_pa} Pa, over the limit {limit_pa} Pa"
        );
        checked += 1;
    }
    assert!(
        checked >= 9,
        "{scenario}: only {checked} contacts with a limit"
    );
}
