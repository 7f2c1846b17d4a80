//! The command line as a user meets it: the paper scenarios run and write the CSV contract, and
//! every kind of bad input gets one clear message naming the file, the field and the value,
//! exit code 2 and no panic. A run that leaves a Frenet region stops cleanly with exit code 1
//! and keeps the CSV written so far; one interrupted by SIGINT or SIGTERM stops at the next
//! tick, says where, keeps every output and exits 130 or 143.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{BIN, dnmm, stderr};

fn asset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios")
        .join(name)
}

const HEADER_3: &str = "engine,t,x,y,theta,l,theta_err,s,q1,q2,q3,ee_x,ee_z,ee_x_err,ee_z_err,l_m,theta_m_err,s_m,u1,u2,v,omega,det_k";

/// Indices of `l_m` and `u2` in a row of [`check_csv`] (the `engine` cell left out).
const L_M: usize = 14;
const U2: usize = 18;

fn check_csv(path: &Path, rows: usize) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HEADER_3));
    let data: Vec<Vec<f64>> = lines
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            assert_eq!(cells.len(), 23, "{line}");
            assert_eq!(cells[0], "ideal");
            cells[1..]
                .iter()
                .map(|c| c.parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(data.len(), rows);
    assert!(data.iter().flatten().all(|v| v.is_finite()));
    data
}

#[test]
fn paper_scenarios_write_the_csv_contract() {
    let dir = tempfile::tempdir().unwrap();
    // The default: the built-in paper-orientation scenario, from any directory.
    let csv = dir.path().join("default.csv");
    let out = Command::new(BIN)
        .current_dir(dir.path())
        .args([
            "run",
            "--engine",
            "ideal",
            "--headless",
            "--csv",
            "default.csv",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let data = check_csv(&csv, 60_001);
    let first = &data[0];
    assert_eq!(
        &first[..4],
        &[0.0, 0.0, 2.0, 3.0 * std::f64::consts::PI / 4.0]
    );
    assert!((data[1][0] - 0.001).abs() < 1e-12);
    let last = data.last().unwrap();
    assert!((last[0] - 60.0).abs() < 1e-9);
    assert!(
        last[4].abs() < 5e-3 && last[L_M].abs() < 1e-6,
        "l = {}, l_m = {}",
        last[4],
        last[L_M]
    );

    let csv = dir.path().join("no-orientation.csv");
    let file = asset("paper-no-orientation.toml");
    let out = dnmm(&[
        "run",
        "--scenario",
        file.to_str().unwrap(),
        "--engine",
        "ideal",
        "--headless",
        "--duration",
        "5",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("singular passage"), "{stdout}");
    check_csv(&csv, 5_001);
}

#[test]
fn overrides_reach_every_field() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("o.csv");
    let out = dnmm(&[
        "run",
        "--engine",
        "ideal",
        "--duration",
        "0.5",
        "--csv",
        csv.to_str().unwrap(),
        "--set",
        "simulation.control_period_s=0.01",
        "--set",
        "ideal.mode=continuous",
        "--set",
        "arm.link_lengths_m[2]=0.25",
        "--set",
        "limits.u2_rad_s=1.5",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let data = check_csv(&csv, 51);
    assert!(
        data.iter().all(|r| r[U2].abs() <= 1.5 + 1e-12),
        "u2 limited"
    );
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn paper_text() -> String {
    std::fs::read_to_string(asset("paper-orientation.toml")).unwrap()
}

/// Runs with a bad input and checks exit code 2, no panic, and that the message has every
/// expected fragment.
fn rejects(args: &[&str], fragments: &[&str]) {
    let out = dnmm(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "args {args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for f in fragments {
        assert!(err.contains(f), "args {args:?}: message lacks `{f}`: {err}");
    }
}

#[test]
fn bad_scenario_files_are_rejected_with_file_field_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let paper = paper_text();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "syntax.toml",
            "name = = \"x\"\n".to_owned(),
            vec!["syntax.toml", "not valid TOML"],
        ),
        (
            "unknown.toml",
            paper.replace("[arm]\n", "[arm]\nwheel_count = 3\n"),
            vec!["unknown.toml", "arm", "unknown field `wheel_count`"],
        ),
        (
            "type.toml",
            paper.replace(
                "link_lengths_m = [0.65, 0.65, 0.2]",
                "link_lengths_m = \"long\"",
            ),
            vec!["type.toml", "arm.link_lengths_m", "long"],
        ),
        (
            "missing.toml",
            paper.replace("k3_per_s = 1.0", ""),
            vec!["missing.toml", "platform.controller", "k3_per_s"],
        ),
        (
            "nan.toml",
            paper.replace("radius_m = 0.25", "radius_m = nan"),
            vec!["nan.toml", "arm.path.radius_m", "NaN", "finite"],
        ),
        (
            "inf.toml",
            paper.replace("v_m_s = 1.0 ", "v_m_s = inf "),
            vec!["inf.toml", "platform.controller.v_m_s", "inf"],
        ),
        (
            "length.toml",
            paper.replace("[0.65, 0.65, 0.2]", "[0.65, -0.65, 0.2]"),
            vec!["length.toml", "arm.link_lengths_m[1]", "-0.65"],
        ),
        (
            "radius.toml",
            paper.replace("radius_m = 0.25", "radius_m = -0.25"),
            vec!["radius.toml", "arm.path.radius_m", "-0.25"],
        ),
        (
            "ratio.toml",
            paper.replace("gear_ratios = [1.0, 2.0]", "gear_ratios = [0.0, 2.0]"),
            vec!["ratio.toml", "arm.gear_ratios[0]", "0"],
        ),
        (
            "one-link.toml",
            paper
                .replace("[0.65, 0.65, 0.2]", "[0.65]")
                .replace("gear_ratios = [1.0, 2.0]", "gear_ratios = []")
                .replace(
                    "initial_joints_rad = [0.0, 0.6732, -1.0471975511965976]",
                    "initial_joints_rad = [0.5]",
                ),
            vec!["one-link.toml", "arm.link_lengths_m", "[2, 64] links"],
        ),
        (
            "joints.toml",
            paper.replace(
                "initial_joints_rad = [0.0, 0.6732, -1.0471975511965976]",
                "initial_joints_rad = [0.0, 0.6732]",
            ),
            vec!["joints.toml", "arm.initial_joints_rad", "3 angles"],
        ),
        (
            "lambda.toml",
            paper.replace("[[1.0, 0.0], [0.0, 1.0]]", "[[1.0, 2.0], [0.0, 1.0]]"),
            vec![
                "lambda.toml",
                "arm.controller.lambda_per_s",
                "symmetric positive definite",
            ],
        ),
        (
            "period.toml",
            paper.replace("control_period_s = 0.001", "control_period_s = 0.0"),
            vec!["period.toml", "simulation.control_period_s", "0"],
        ),
        // The end effector starts at (1.344, 0.332) m: a circle centred there has it at its centre.
        (
            "frenet.toml",
            paper.replace(
                "center_m = [1.0, 0.6]",
                "center_m = [1.3443646903724802, 0.3322012594255627]",
            ),
            vec![
                "frenet.toml",
                "arm.initial_joints_rad",
                "outside the region",
            ],
        ),
        (
            "open.toml",
            paper.replace("kind = \"line\"", "kind = \"spiral\""),
            vec!["open.toml", "platform.path", "spiral"],
        ),
    ];
    for (name, text, fragments) in cases {
        let path = write(d, name, &text);
        rejects(
            &["run", "--headless", "--scenario", path.to_str().unwrap()],
            &fragments,
        );
        rejects(&["check", "--scenario", path.to_str().unwrap()], &fragments);
    }
    rejects(
        &["run", "--scenario", d.join("nope.toml").to_str().unwrap()],
        &["nope.toml", "cannot read"],
    );
}

#[test]
fn bad_flags_and_overrides_are_rejected() {
    rejects(
        &["run", "--set", "arm.no_such_field=1"],
        &["--set arm.no_such_field=1", "unknown field `no_such_field`"],
    );
    rejects(
        &["run", "--set", "arm.path.radius_m=-1"],
        &[
            "paper-orientation",
            "arm.path.radius_m",
            "-1",
            "--set arm.path.radius_m=-1",
        ],
    );
    rejects(
        &["run", "--set", "arm.link_lengths_m[7]=1"],
        &["--set arm.link_lengths_m[7]=1", "out of range"],
    );
    rejects(
        &["run", "--set", "arm.gear_ratios=nan"],
        &["--set arm.gear_ratios=nan", "finite"],
    );
    rejects(
        &["run", "--set", "ideal.mode=fast"],
        &["--set ideal.mode=fast", "fast"],
    );
    rejects(
        &["run", "--set", "novalue"],
        &["--set novalue", "dotted.key=value"],
    );
    rejects(&["run", "--duration", "-1"], &["--duration", "-1"]);
    rejects(&["run", "--duration", "abc"], &["abc"]);
    rejects(&["run", "--engine", "warp"], &["warp"]);
    rejects(
        &[
            "run",
            "--csv",
            "/nonexistent-dir/x.csv",
            "--duration",
            "0.1",
        ],
        &["--csv", "/nonexistent-dir/x.csv"],
    );
    rejects(&["scenarios", "--print", "nope"], &["nope"]);
}

#[test]
fn leaving_the_frenet_region_stops_cleanly_and_keeps_the_csv() {
    // The platform starts 0.5 m from the centre of a 2 m circle, heading through the centre,
    // with gains too weak and a turn rate too limited to avoid it: it crosses the centre and
    // leaves the region. (Unlimited, the curvature feed-forward spins it around the centre.)
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("stop.csv");
    let out = dnmm(&[
        "run",
        "--engine",
        "ideal",
        "--csv",
        csv.to_str().unwrap(),
        "--set",
        "platform.path={kind = \"circle\", center_m = [0.0, 0.0], radius_m = 2.0, direction = \"counter-clockwise\"}",
        "--set",
        "platform.initial={x_m = 0.0, y_m = 0.5, theta_rad = -1.5707963267948966}",
        "--set",
        "platform.controller.k2_per_m2=0.0001",
        "--set",
        "platform.controller.k3_per_s=0.0001",
        "--set",
        "limits.omega_rad_s=0.5",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("left the region"), "{}", stderr(&out));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = text.lines().count() - 1;
    assert!(rows > 100 && rows < 60_001, "{rows} rows");
    let last_t: f64 = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(last_t > 0.4 && last_t < 5.0, "stopped at {last_t}");
}

#[test]
fn check_and_scenarios_commands() {
    let out = dnmm(&[
        "check",
        "--scenario",
        asset("paper-orientation-singular.toml").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let out = dnmm(&["scenarios"]);
    let listing = String::from_utf8_lossy(&out.stdout);
    assert!(listing.contains("paper-orientation") && listing.contains("paper-no-orientation"));
    let out = dnmm(&["scenarios", "--print", "paper-no-orientation"]);
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        std::fs::read_to_string(asset("paper-no-orientation.toml")).unwrap()
    );
    // A built-in scenario by name.
    let out = dnmm(&[
        "run",
        "--engine",
        "ideal",
        "--scenario",
        "paper-no-orientation",
        "--duration",
        "0.1",
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_closed_composite_route_is_followed_lap_after_lap() {
    // 80 m stadium of lines and arcs, one lap in 80 s; s must run on continuously past the
    // closure instead of jumping back to 0.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("route.csv");
    let file = asset("stadium-route.toml");
    let out = dnmm(&[
        "run",
        "--engine",
        "ideal",
        "--scenario",
        file.to_str().unwrap(),
        "--duration",
        "100",
        "--csv",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let data = check_csv(&csv, 100_001);
    let last = data.last().unwrap();
    assert!(last[4].abs() < 1e-3, "l = {}", last[4]);
    assert!(last[6] > 99.0, "s = {}", last[6]);
    assert!(
        data.windows(2).all(|w| (w[1][6] - w[0][6]).abs() < 0.01),
        "s jumps"
    );
}

#[test]
fn a_physics_step_too_small_for_the_control_period_is_refused() {
    // 1e-300 s is a "whole number" (1e297) of steps per 1 ms period: accepted, the run would
    // never end.
    rejects(
        &["check", "--set", "physical.solver.dt_s=1e-300"],
        &["physical.solver.dt_s", "1e-300", "10000"],
    );
    rejects(
        &[
            "run",
            "--engine",
            "physical",
            "--set",
            "physical.solver.dt_s=1e-300",
        ],
        &["physical.solver.dt_s", "--set physical.solver.dt_s=1e-300"],
    );
}

/// Starts a 60 s physical run writing a CSV (and a recording with `save`), sends `signal` (by
/// `kill`) once rows arrive, and checks the clean stop: exit `code`, the summary, a line naming
/// the signal and the simulated time, and a CSV that ends on a whole row at that time; returns
/// that time.
fn interrupted_run_stops_cleanly(signal: &str, code: i32, save: Option<&Path>) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let destination = match save {
        Some(rrd) => vec!["--save", rrd.to_str().unwrap()],
        None => vec!["--headless"],
    };
    let mut child = Command::new(BIN)
        .arg("run")
        .args(destination)
        .args([
            "--scenario",
            "bounded-orientation",
            "--engine",
            "physical",
            "--duration",
            "60",
            "--csv",
            csv.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    // A second of simulated time, so that the stop falls mid-run.
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 1000 {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended before the signal: {status}");
        }
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no CSV rows after 300 s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let sent = Command::new("kill")
        .args(["-s", signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(code),
        "SIG{signal}: {:?}\n{stdout}\n{err}",
        out.status
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        stdout.contains("[physical]") && stdout.contains("ticks to t ="),
        "{stdout}"
    );
    let prefix = format!("interrupted by SIG{signal}: stopped at t = ");
    let line = err
        .lines()
        .find(|l| l.starts_with(&prefix))
        .unwrap_or_else(|| panic!("no `{prefix}` line: {err}"));
    let said_s: f64 = line[prefix.len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.ends_with('\n'), "the CSV ends inside a row");
    let header_cells = text.lines().next().unwrap().split(',').count();
    let last = text.lines().last().unwrap();
    let cells: Vec<&str> = last.split(',').collect();
    assert_eq!(cells.len(), header_cells, "{last}");
    let last_s: f64 = cells[1].parse().unwrap();
    assert!(
        (last_s - said_s).abs() < 2e-3 && last_s < 59.0,
        "the CSV ends at t = {last_s} s, the message says {said_s} s"
    );
    said_s
}

#[test]
fn sigint_stops_a_headless_run_at_the_next_tick_with_exit_130() {
    interrupted_run_stops_cleanly("INT", 130, None);
}

#[test]
fn sigterm_stops_a_recorded_run_at_the_next_tick_with_exit_143() {
    // With a recording: it is flushed whole, its last logged tick within `--log-every` (10)
    // ticks of the stop.
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let stopped_s = interrupted_run_stops_cleanly("TERM", 143, Some(&rrd));
    let file = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let mut last_ns = i64::MIN;
    for msg in rerun::external::re_log_encoding::DecoderApp::decode_lazy(file) {
        let rerun::log::LogMsg::ArrowMsg(_, arrow) = msg.unwrap() else {
            continue;
        };
        let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).unwrap();
        if let Some((_, times)) = chunk
            .timelines()
            .iter()
            .find(|(n, _)| n.as_str() == "sim_time")
        {
            last_ns = last_ns.max(times.times_raw().iter().copied().max().unwrap_or(i64::MIN));
        }
    }
    let last_s = last_ns as f64 * 1e-9;
    assert!(
        (stopped_s - last_s).abs() <= 0.011,
        "the recording ends at t = {last_s} s, the run stopped at {stopped_s} s"
    );
}
