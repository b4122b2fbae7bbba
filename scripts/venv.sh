#!/usr/bin/env bash
# Creates .venv with the Python side (fmpy, numpy, pytest, scipy, matplotlib) if it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! .venv/bin/python -c "import fmpy, numpy, pytest, scipy, matplotlib" 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --upgrade pip
  .venv/bin/pip install --quiet -r tests/python/requirements.txt
fi
