//! The Python package `crates/py` as a user gets it: `crates/py/setup.sh` installs it into
//! `crates/py/.venv` the way `pip install ./crates/py` does (maturin, pyo3), then its pytest
//! suite (`crates/py/tests/`) runs against this build's `dnmm` binary: scenarios, bad input and
//! its messages, run records equal to the CLI's CSV bit for bit, the GIL released, Ctrl-C,
//! Python laws, the Gymnasium environment under `check_env`, and `examples/python/` (the
//! script and the notebook, executed).
//!
//! Needs python3 with venv and pip, and PyPI and crates.io; the first build of the extension
//! module compiles the engine crates again in `target/py` (a few minutes).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use std::path::Path;
use std::process::Command;

#[test]
fn the_python_package_installs_and_passes_its_suite() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let py = root.join("crates/py");
    let setup = Command::new("bash")
        .arg(py.join("setup.sh"))
        .status()
        .expect("bash runs");
    assert!(setup.success(), "crates/py/setup.sh failed");
    let out = Command::new(py.join(".venv/bin/python"))
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(py.join("tests"))
        .env("DNMM_BIN", common::BIN)
        .current_dir(&py)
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
