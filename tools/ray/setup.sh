#!/usr/bin/env bash
# Creates tools/ray/.venv with the Ray driver's requirements (what tests/ray_sweep.rs and
# `tools/ray/dnmm_ray.py` need). Idempotent: a venv that already satisfies them is kept.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
venv=$here/.venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
"$venv/bin/python" -c 'import ray; print(f"ray {ray.__version__} in '"$venv"'")'
