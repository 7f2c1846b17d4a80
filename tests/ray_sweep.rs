//! The Ray driver `tools/ray/dnmm_ray.py` on a real local Ray cluster: a 20-run sweep of short
//! physical runs from a scenario file, some failing, through Ray in 7 tasks equals, row for row
//! (but `wall_s`), the same sweep through `dnmm sweep`; with one Ray worker killed (SIGKILL)
//! while it runs a task, Ray runs the task again and every row still arrives; flags the driver
//! owns, a bad sweep flag, a missing binary and an unwritable output are refused before any
//! task starts. The first sweep starts its own cluster (`--num-cpus 2`); the second joins
//! `$RAY_ADDRESS` when it is set (`.ci/run` starts one with `ray start --head`).
//!
//! Needs Python with Ray: `DNMM_RAY_PYTHON`, else `tools/ray/.venv`, which the test makes with
//! `tools/ray/setup.sh` (python3 and PyPI) when it is missing.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{BIN, dnmm, stderr, sweep_rows as rows};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// 20 short physical runs from random joints, some with a negative link, which fail (a row
/// with its reason, which names the scenario). The scenario is a file, `mine.toml` (the
/// built-in bounded-orientation), which the driver ships to the workers.
const SWEEP: &[&str] = &[
    "--scenario",
    "mine.toml",
    "--engine",
    "physical",
    "--duration",
    "1.5",
    "--draws",
    "20",
    "--seed",
    "5",
    "--set",
    "arm.initial_joints_rad[0]=-3.0..3.0",
    "--set",
    "arm.initial_joints_rad[1]=-3.0..3.0",
    "--set",
    "arm.link_lengths_m[2]=0.2,0.3,-0.1",
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The Python with Ray: `DNMM_RAY_PYTHON`, else the venv of `tools/ray/setup.sh`, which is
/// made on first use.
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("DNMM_RAY_PYTHON") {
        return PathBuf::from(p);
    }
    static SETUP: std::sync::Once = std::sync::Once::new();
    let p = root().join("tools/ray/.venv/bin/python");
    SETUP.call_once(|| {
        if !p.exists() {
            let o = Command::new("bash")
                .arg(root().join("tools/ray/setup.sh"))
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "tools/ray/setup.sh could not install Ray (it needs python3 and PyPI): {}",
                stderr(&o)
            );
        }
    });
    p
}

/// The driver, run in `dir` (where `mine.toml` is), with `options` before the sweep's `--`.
fn driver(dir: &Path, out: &Path, options: &[&str]) -> Command {
    let mut c = Command::new(python());
    c.current_dir(dir)
        .arg(root().join("tools/ray/dnmm_ray.py"))
        .args(["--dnmm", BIN, "--quiet", "--out", out.to_str().unwrap()])
        .args(options)
        .arg("--")
        .args(SWEEP);
    c
}

/// The pid of a Ray worker that is running a `run_shard` task: its process title says so and
/// its child is a `dnmm sweep`.
fn busy_worker() -> Option<u32> {
    let ps = Command::new("ps")
        .args(["-eo", "pid=,ppid=,args="])
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&ps.stdout);
    let procs: Vec<(u32, u32, String)> = text
        .lines()
        .filter_map(|l| {
            let mut f = l.split_whitespace();
            let pid = f.next()?.parse().ok()?;
            let ppid = f.next()?.parse().ok()?;
            Some((pid, ppid, f.collect::<Vec<_>>().join(" ")))
        })
        .collect();
    procs.iter().find_map(|(pid, _, args)| {
        let busy = args.starts_with("ray::run_shard")
            && procs
                .iter()
                .any(|(_, ppid, a)| ppid == pid && a.contains("dnmm sweep"));
        busy.then_some(*pid)
    })
}

#[test]
fn a_ray_sweep_equals_dnmm_sweep_even_when_a_worker_dies() {
    let dir = tempfile::tempdir().unwrap();
    let o = dnmm(&["scenarios", "--print", "bounded-orientation"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(dir.path().join("mine.toml"), &o.stdout).unwrap();
    let whole = dir.path().join("whole.csv");
    let o = Command::new(BIN)
        .current_dir(dir.path())
        .arg("sweep")
        .args(SWEEP)
        .args(["--jobs", "2", "--quiet", "--out", whole.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = rows(&whole);
    assert_eq!(reference.len(), 20);
    let ok = reference
        .iter()
        .filter(|r| r.contains(",physical,ok,"))
        .count();
    let failed: Vec<&String> = reference
        .iter()
        .filter(|r| r.contains(",failed,"))
        .collect();
    assert!(ok >= 5 && !failed.is_empty(), "{reference:?}");
    assert!(failed.iter().all(|r| r.contains("mine.toml")), "{failed:?}");

    // Refused before any cluster starts.
    let bad = dir.path().join("bad.csv");
    for (options, extra, says) in [
        (vec![], vec!["--out=x.csv"], "sets this flag"),
        (vec![], vec!["--set", "x=1..0"], "range is empty"),
        (
            vec!["--dnmm", "/nonexistent/dnmm"],
            vec![],
            "/nonexistent/dnmm: cannot run it",
        ),
        (
            vec!["--out", "/nonexistent/x.csv"],
            vec![],
            "not a writable folder",
        ),
    ] {
        let o = driver(dir.path(), &bad, &options)
            .args(&extra)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{options:?} {extra:?}: {}",
            stderr(&o)
        );
        assert!(
            stderr(&o).contains(says),
            "{options:?} {extra:?}: {}",
            stderr(&o)
        );
        assert!(!bad.exists());
    }

    // A new local cluster of 2 CPUs; 7 tasks, so most hold several runs.
    let ray = dir.path().join("ray.csv");
    let o = driver(dir.path(), &ray, &["--num-cpus", "2", "--tasks", "7"])
        .env_remove("RAY_ADDRESS")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(rows(&ray), reference);

    // The same sweep, one task per run, with a worker killed in the middle of a task.
    let killed = dir.path().join("killed.csv");
    let own_cluster: &[&str] = match std::env::var_os("RAY_ADDRESS") {
        Some(_) => &[],
        None => &["--num-cpus", "2"],
    };
    let mut child = driver(dir.path(), &killed, own_cluster)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    let victim = loop {
        if let Some(pid) = busy_worker() {
            break pid;
        }
        if child.try_wait().unwrap().is_some() {
            let o = child.wait_with_output().unwrap();
            panic!(
                "the driver ended before a worker was seen running a task: {}",
                stderr(&o)
            );
        }
        assert!(Instant::now() < deadline, "no Ray worker ran a task");
        std::thread::sleep(Duration::from_millis(20));
    };
    let kill = Command::new("kill")
        .args(["-9", &victim.to_string()])
        .status();
    assert!(kill.unwrap().success(), "kill -9 {victim}");
    assert!(
        child.try_wait().unwrap().is_none(),
        "the sweep was still going when its worker died"
    );
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        rows(&killed),
        reference,
        "every row despite the killed worker"
    );
}
