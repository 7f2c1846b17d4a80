//! A viewer that goes away mid-run must not take the simulation with it. The binary streams to
//! a real Rerun gRPC endpoint: a second `dnmm` serving the web viewer (`--web`; the same gRPC
//! server a native viewer listens with). The test kills that process while the run is going (the
//! connection is severed, as when a viewer window is closed or crashes), and the run must still
//! reach its end, exit with success, write every CSV row, and say that the viewer missed the rest.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{BIN, free_port, serve_web_viewer};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn the_run_finishes_and_keeps_its_csv_when_the_viewer_goes_away() {
    let (port, web_port) = (free_port(), free_port());
    let mut viewer = serve_web_viewer(web_port, port, "0.01", true);
    let started = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "the viewer never listened"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let duration_s = 8.0;
    let child = Command::new(BIN)
        .args([
            "run",
            "--engine",
            "both",
            "--duration",
            &duration_s.to_string(),
            "--log-every",
            "1",
            "--connect",
            &format!("rerun+http://127.0.0.1:{port}/proxy"),
            "--csv",
            csv.to_str().unwrap(),
            "--quiet",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The run is under way once the CSV's first buffer reached the disk.
    let waited = Instant::now();
    while std::fs::metadata(&csv).map_or(0, |m| m.len()) == 0 {
        assert!(
            waited.elapsed() < Duration::from_secs(60),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    viewer.kill().unwrap();
    viewer.wait().unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    let text = std::fs::read_to_string(&csv).unwrap();
    let last_t = |engine: &str| -> (usize, f64) {
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with(&format!("{engine},")))
            .collect();
        let t = rows.last().unwrap().split(',').nth(1).unwrap();
        (rows.len(), t.parse().unwrap())
    };
    let ticks = (duration_s * 1000.0) as usize + 1;
    for engine in ["ideal", "physical"] {
        let (rows, t) = last_t(engine);
        assert_eq!(rows, ticks, "{engine}: every tick has its row");
        assert!((t - duration_s).abs() < 1e-9, "{engine} ended at {t}");
    }
    assert!(
        stderr.contains("went away during the run"),
        "the user is told the viewer missed data: {stderr}"
    );
}
