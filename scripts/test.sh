#!/usr/bin/env bash
# All tests: Rust (optimised: the DEM tests are physics) and pytest + fmpy on the packaged FMU.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --tests
cargo run --release --quiet --bin package-fmu
cargo test --release
.venv/bin/python -m pytest tests/python -q
