//! Helpers shared by the tests that drive the `dnmm` binary, the bounded strategy's
//! acceptance judge (`strategy`), a run's CSV read back per engine with the contact-pressure
//! check (`rows`), and the gate every judge reads measured values through (`finite`: a NaN or a
//! missing value fails).

#![allow(dead_code, clippy::expect_used)]

pub mod finite;
pub mod rows;
pub mod rrd;
pub mod strategy;

use std::net::TcpListener;
use std::process::{Child, Command, Output, Stdio};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_dnmm");

/// Runs the binary; `run` without a stream destination gets `--headless`, since with no viewer
/// around it would otherwise serve the web viewer and wait to be interrupted.
pub fn dnmm(args: &[&str]) -> Output {
    let mut args = args.to_vec();
    if args.first() == Some(&"run")
        && !args
            .iter()
            .any(|a| matches!(*a, "--headless" | "--save" | "--connect"))
    {
        args.insert(1, "--headless");
    }
    Command::new(BIN)
        .args(&args)
        .output()
        .expect("the binary runs")
}

/// The standard error of a run, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The rows of a sweep summary with `wall_s` blanked, the one column that differs between two
/// runs of the same sweep. Only `reason`, the last column, may hold a comma in the tests' sweeps.
pub fn sweep_rows(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("the summary is readable");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let wall = header.iter().position(|h| *h == "wall_s");
    lines
        .map(|l| {
            let mut f: Vec<&str> = l.splitn(header.len(), ',').collect();
            if let Some(w) = wall.filter(|&w| w < f.len()) {
                f[w] = "";
            }
            f.join(",")
        })
        .collect()
}

/// A port nobody listens on right now.
pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// Starts `dnmm run` for `duration_s` with no display, so that it serves the bundled web viewer
/// on `web_port` and the recording on `grpc_port`, and keeps serving after the run: by its own
/// choice when no viewer listens on the default port, or always with `forced` (`--web`).
/// Stdout is piped (it prints the URL), stderr dropped.
pub fn serve_web_viewer(web_port: u16, grpc_port: u16, duration_s: &str, forced: bool) -> Child {
    Command::new(BIN)
        .args(["run", "--duration", duration_s])
        .args(forced.then_some("--web"))
        .args(["--web-port", &web_port.to_string()])
        .args(["--grpc-port", &grpc_port.to_string()])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary starts")
}
