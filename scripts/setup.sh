#!/usr/bin/env bash
# Machine set-up shared by the README's two commands: the Debian packages the
# build needs (installed with apt when running as root, or with sudo when that
# works without a password), then the Python venv. What cannot be installed
# here is named in one line, with the command that would install it.
#   setup.sh          packages for the main job (python3-venv where Python needs it)
#   setup.sh --tests  also libclang-dev (bindgen in fmi-sys, the independent
#                     FMU importer the Rust tests use)
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo not found: install Rust stable (https://rustup.rs), then rerun" >&2
  exit 1
fi
if ! command -v python3 >/dev/null 2>&1; then
  echo "setup: python3 not found: install Python 3.9 or newer with venv and pip, then rerun" >&2
  exit 1
fi

need=()
# A Python that cannot make a venv with pip (Debian's python3 without python3-venv).
if ! .venv/bin/python -c "import sys" 2>/dev/null && ! python3 -c "import ensurepip, venv" 2>/dev/null; then
  need+=(python3-venv)
fi
if [ "${1:-}" = "--tests" ]; then
  # bindgen finds libclang through clang-sys. On Debian the package is the
  # answer; elsewhere any libclang*.so on the usual paths, or LIBCLANG_PATH.
  if [ -n "${LIBCLANG_PATH:-}" ]; then
    :
  elif command -v dpkg >/dev/null 2>&1; then
    dpkg -s libclang-dev >/dev/null 2>&1 || need+=(libclang-dev)
  elif ! ls /usr/lib/llvm-*/lib/libclang*.so* /usr/lib/*/libclang*.so* >/dev/null 2>&1; then
    need+=(libclang-dev)
  fi
fi

if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    sudo=()
  elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    sudo=(sudo -n)
  else
    echo "setup: missing ${need[*]}: run 'sudo apt-get install -y ${need[*]}' (or set LIBCLANG_PATH), then rerun" >&2
    exit 1
  fi
  if ! command -v apt-get >/dev/null 2>&1; then
    echo "setup: missing ${need[*]} and no apt-get: install them with your package manager, then rerun" >&2
    exit 1
  fi
  echo "setup: installing ${need[*]} with apt-get"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" apt-get install -y -qq "${need[@]}" >/dev/null
fi

bash scripts/venv.sh
