//! The Python package `crates/py` as a user gets it: `crates/py/setup.sh` installs it into
//! `crates/py/.venv` the way `pip install ./crates/py` does (maturin, pyo3), then its pytest
//! suite (`crates/py/tests/`) runs against this build's `dnmm` binary: scenarios, bad input and
//! its messages, run records equal to the CLI's CSV bit for bit, the GIL released, Ctrl-C,
//! Python laws, the Gymnasium environment under `check_env`, and `examples/python/` (the
//! script and the notebook, executed).
//!
//! Needs python3 with venv and pip, and PyPI and crates.io; the first build of the extension
//! module compiles the engine crates again in `target/py` (a few minutes). A second test saves a
//! recording from Python (`dnmm.run(save=…)`) and decodes it beside the command line's `--save`
//! of the same run: the same entities and, tick for tick, the same series and transforms.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// `crates/py`, with its venv set up once for every test here (`crates/py/setup.sh`; the tests
/// run in parallel and must not install into one venv at once).
fn package() -> &'static Path {
    static SETUP: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let done = SETUP.get_or_init(|| {
        let py = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/py");
        let status = Command::new("bash")
            .arg(py.join("setup.sh"))
            .status()
            .map_err(|e| format!("bash: {e}"))?;
        if status.success() {
            Ok(py)
        } else {
            Err("crates/py/setup.sh failed".to_owned())
        }
    });
    match done {
        Ok(py) => py,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn the_python_package_installs_and_passes_its_suite() {
    let py = package();
    let out = Command::new(py.join(".venv/bin/python"))
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(py.join("tests"))
        .env("DNMM_BIN", common::BIN)
        .current_dir(py)
        .output()
        .expect("pytest runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{text}");
    assert!(out.status.success(), "the Python suite failed:\n{text}");
    assert!(
        !text.contains("skipped"),
        "a Python test was skipped:\n{text}"
    );
}

#[test]
fn a_recording_saved_from_python_holds_what_the_command_line_s_does() {
    let py = package();
    let dir = tempfile::tempdir().unwrap();
    let (from_py, from_cli) = (dir.path().join("py.rrd"), dir.path().join("cli.rrd"));
    let script = format!(
        "import dnmm; dnmm.run('bounded-orientation', engine='both', duration=1, save={:?})",
        from_py.to_str().unwrap()
    );
    let out = Command::new(py.join(".venv/bin/python"))
        .args(["-c", &script])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = common::dnmm(&[
        "run",
        "--scenario",
        "bounded-orientation",
        "--duration",
        "1",
        "--quiet",
        "--save",
        from_cli.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", common::stderr(&out));
    // Rows per entity in time order: the logging thread cuts its chunks as it goes.
    let sorted = |mut c: common::rrd::Columns| {
        for rows in c.values_mut() {
            rows.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.partial_cmp(&b.1).unwrap()));
        }
        c
    };
    let (py_entities, py_scalars, py_translations, py_rotations) = common::rrd::decode(&from_py);
    let (cli_entities, cli_scalars, cli_translations, cli_rotations) =
        common::rrd::decode(&from_cli);
    let (py_scalars, py_translations, py_rotations) = (
        sorted(py_scalars),
        sorted(py_translations),
        sorted(py_rotations),
    );
    let (cli_scalars, cli_translations, cli_rotations) = (
        sorted(cli_scalars),
        sorted(cli_translations),
        sorted(cli_rotations),
    );
    assert!(py_entities.len() > 50, "{} entities", py_entities.len());
    // (Which of an entity's chunks, its static style or its series, comes last in the file
    // varies with the logging thread's batching: compare the entities.)
    let only = |a: &std::collections::BTreeMap<String, bool>,
                b: &std::collections::BTreeMap<String, bool>| {
        // The layout's containers and views have new ids in every recording.
        a.keys()
            .filter(|k| !k.starts_with("blueprint:") && !b.contains_key(*k))
            .cloned()
            .collect::<Vec<_>>()
    };
    let (only_py, only_cli) = (
        only(&py_entities, &cli_entities),
        only(&cli_entities, &py_entities),
    );
    let layout = |e: &std::collections::BTreeMap<String, bool>| {
        e.keys().filter(|k| k.starts_with("blueprint:")).count()
    };
    assert_eq!(
        layout(&py_entities),
        layout(&cli_entities),
        "the same layout"
    );
    assert!(
        only_py.is_empty() && only_cli.is_empty(),
        "entities only from Python: {only_py:?}; only from the command line: {only_cli:?}"
    );
    assert_eq!(py_scalars, cli_scalars, "the same series, tick for tick");
    assert_eq!(py_translations, cli_translations);
    assert_eq!(py_rotations, cli_rotations);
}
