//! `dnmm sweep` through the binary: a grid runs every combination and writes one row per run
//! in run order; a bad value inside the sweep is a failed row naming the field, not a crash;
//! the rows do not depend on how many runs go at once (each run is deterministic and the
//! writer restores run order); and malformed flags are refused with exit code 2 before anything
//! runs.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::dnmm;

fn table(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    // No field of these sweeps holds a comma except `reason`, which is last.
    let rows = lines
        .map(|l| l.splitn(29, ',').map(str::to_owned).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_grid_runs_every_combination_and_keeps_failures_as_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.csv");
    let o = dnmm(&[
        "sweep",
        "--duration",
        "2",
        "--set",
        "arm.controller.lambda_l_per_s=0.5,1.0",
        "--set",
        "arm.link_lengths_m[2]=0.2,-0.1,0.3",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = table(&out);
    assert_eq!(
        &header[..6],
        [
            "run",
            "sweep",
            "sweep_runs",
            "arm.controller.lambda_l_per_s",
            "arm.link_lengths_m[2]",
            "engine"
        ]
    );
    assert_eq!(rows.len(), 6);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], k.to_string(), "run order");
        assert_eq!((row[1].len(), row[2].as_str()), (16, "6"), "sweep identity");
        assert_eq!(row[1], rows[0][1], "one fingerprint for the whole sweep");
        let failed = row[col("status")] == "failed";
        assert_eq!(failed, row[4] == "-0.1", "row {k}: {row:?}");
        if failed {
            let reason = row[col("reason")].as_str();
            assert!(reason.contains("link_lengths_m"), "{reason}");
        } else {
            assert_eq!(row[col("end_s")], "2.0");
        }
    }
}

#[test]
fn rows_do_not_depend_on_the_number_of_jobs() {
    let dir = tempfile::tempdir().unwrap();
    let mut tables = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.path().join(format!("sweep{jobs}.csv"));
        let o = dnmm(&[
            "sweep",
            "--duration",
            "3",
            "--draws",
            "6",
            "--seed",
            "11",
            "--set",
            "arm.initial_joints_rad[0]=-3.0..3.0",
            "--set",
            "limits.u1_rad_s=3",
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (header, rows) = table(&out);
        let wall = header.iter().position(|h| h == "wall_s").unwrap();
        let rows: Vec<Vec<String>> = rows
            .into_iter()
            .map(|mut r| {
                r.remove(wall);
                r
            })
            .collect();
        tables.push(rows);
    }
    assert_eq!(tables[0].len(), 6);
    assert_eq!(tables[0], tables[1]);
}

#[test]
fn malformed_sweep_flags_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    let out = out.to_str().unwrap();
    for (args, says) in [
        (
            vec!["--set", "arm.initial_joints_rad[0]=0..1"],
            "needs --draws",
        ),
        (vec!["--set", "a=1..0", "--draws", "3"], "range is empty"),
        (vec!["--set", "a=1,,2"], "empty value"),
        (vec!["--set", "a=1", "--set", "a=2"], "given twice"),
        (vec!["--scenario", "/nonexistent.toml"], "nonexistent"),
    ] {
        let mut all = vec!["sweep", "--out", out];
        all.extend(args.iter().copied());
        let o = dnmm(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `arm_converged` for either sign of v2: backwards along Π (v2 < 0) is as converged as
/// forwards when the arm moves as asked.
#[test]
fn an_arm_moving_backwards_as_asked_is_converged() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.csv");
    let o = dnmm(&[
        "sweep",
        "--scenario",
        "bounded-no-orientation",
        "--set",
        "arm.controller.v2_m_s=-0.1,0.1",
        "--engine",
        "ideal",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = table(&out);
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    assert_eq!(rows.len(), 2);
    for row in &rows {
        let v2: f64 = row[col("arm.controller.v2_m_s")].parse().unwrap();
        let rate: f64 = row[col("arm_mean_s_rate_m_s")].parse().unwrap();
        assert!(rate * v2 > 0.0, "v2 = {v2}: mean ṡ {rate}");
        assert_eq!(row[col("arm_converged")], "true", "v2 = {v2}: {row:?}");
    }
}
