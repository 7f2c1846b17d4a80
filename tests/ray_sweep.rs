//! The Ray driver `tools/ray/dnmm_ray.py` on a real local Ray cluster: a 20-run sweep of short
//! physical runs through Ray equals, row for row (but `wall_s`), the same sweep through
//! `dnmm sweep`; with one Ray worker killed (SIGKILL) while it runs a task, Ray runs the task
//! again and every row still arrives; flags the driver owns and bad sweep arguments are refused
//! before any task starts. The first sweep starts its own cluster (`--num-cpus 2`); the second
//! joins `$RAY_ADDRESS` when it is set (`.ci/run` starts one with `ray start --head`).
//!
//! Needs Python with Ray: `DNMM_RAY_PYTHON`, else `tools/ray/.venv`, which the test makes with
//! `tools/ray/setup.sh` (python3 and PyPI) when it is missing.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{BIN, dnmm, stderr, sweep_rows as rows};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SWEEP: &[&str] = &[
    "--scenario",
    "bounded-orientation",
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

fn driver(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(python());
    c.arg(root().join("tools/ray/dnmm_ray.py"))
        .args(["--dnmm", BIN, "--quiet", "--out", out.to_str().unwrap()])
        .args(extra)
        .arg("--")
        .args(SWEEP);
    c
}

/// The pid of a Ray worker that is running a `run_shard` task (its process title says so).
fn busy_worker() -> Option<u32> {
    let ps = Command::new("ps")
        .args(["-eo", "pid=,args="])
        .output()
        .ok()?;
    String::from_utf8_lossy(&ps.stdout).lines().find_map(|l| {
        let (pid, args) = l.trim().split_once(' ')?;
        args.trim_start()
            .starts_with("ray::run_shard")
            .then(|| pid.parse().ok())?
    })
}

#[test]
fn a_ray_sweep_equals_dnmm_sweep_even_when_a_worker_dies() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.csv");
    let mut args = vec!["sweep"];
    args.extend(SWEEP);
    args.extend(["--jobs", "2", "--quiet", "--out", whole.to_str().unwrap()]);
    let o = dnmm(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = rows(&whole);
    assert_eq!(reference.len(), 20);
    assert!(
        reference.iter().all(|r| r.contains(",physical,ok,")),
        "{reference:?}"
    );

    // Refused before any cluster starts.
    let bad = dir.path().join("bad.csv");
    for (extra, says, code) in [
        (vec!["--out=x.csv"], "sets this flag", 2),
        (vec!["--set", "x=1..0"], "range is empty", 2),
    ] {
        let o = Command::new(python())
            .arg(root().join("tools/ray/dnmm_ray.py"))
            .args(["--dnmm", BIN, "--out", bad.to_str().unwrap(), "--"])
            .args(SWEEP)
            .args(&extra)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(code), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{extra:?}: {}", stderr(&o));
        assert!(!bad.exists());
    }

    // A new local cluster of 2 CPUs, one task per run.
    let ray = dir.path().join("ray.csv");
    let o = driver(&ray, &["--num-cpus", "2"])
        .env_remove("RAY_ADDRESS")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(rows(&ray), reference);

    // The same sweep with a worker killed in the middle of a task.
    let killed = dir.path().join("killed.csv");
    let own_cluster: &[&str] = match std::env::var_os("RAY_ADDRESS") {
        Some(_) => &[],
        None => &["--num-cpus", "2"],
    };
    let mut child = driver(&killed, own_cluster)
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
        std::thread::sleep(Duration::from_millis(50));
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
