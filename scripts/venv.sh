#!/usr/bin/env bash
# Creates .venv with the Python side (fmpy, numpy, pytest, scipy, matplotlib, dask's
# distributed) and the repo's own package `python/` (wheelsoil-sweep, wheelsoil-report;
# installed editable) if any of it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! .venv/bin/python -c "import fmpy, numpy, pytest, scipy, matplotlib, distributed, wheelsoil.sweep" 2>/dev/null; then
  if ! .venv/bin/python -c "import sys" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/pip install --quiet --upgrade pip
  fi
  .venv/bin/pip install --quiet -r tests/python/requirements.txt
  .venv/bin/pip install --quiet -e python
fi
