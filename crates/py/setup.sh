#!/usr/bin/env bash
# Makes crates/py/.venv with the Python package's test requirements and installs the package into
# it from this directory, as a user's `pip install ./crates/py` does (maturin builds the extension
# module; Rust and PyPI needed). Run again after a change: pip rebuilds, cargo recompiles only what
# changed. The build goes to target/py (CARGO_TARGET_DIR), apart from the workspace's target/: a
# cargo run by a test must not wait for the lock of the cargo that runs the test.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
venv=$here/.venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
pip=("$venv/bin/python" -m pip --disable-pip-version-check)
"${pip[@]}" install --quiet -r "$here/requirements-test.txt"
CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$here/../../target/py} "${pip[@]}" install --quiet "$here"
"$venv/bin/python" -c 'import dnmm; print(f"dnmm {dnmm.__file__} in '"$venv"'")'
