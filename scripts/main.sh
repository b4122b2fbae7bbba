#!/usr/bin/env bash
# The main job: build the FMU, drive the default scene through it with fmpy,
# print the table and write out/main_job.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo run --release --quiet --bin package-fmu
fmu="${CARGO_TARGET_DIR:-target}/fmu/WheelSoil.fmu"
.venv/bin/python examples/main_job.py --fmu "$fmu" --out out/main_job.png "$@"
