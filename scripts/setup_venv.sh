#!/usr/bin/env bash
# Create (or reuse) .venv with the CPU build of torch and this package in editable mode with the extras named
# by the first argument (default: dev; the test suite needs dev,ray, see the README).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
# torch==2.13.0 first: this machine keeps its CPU build on disk; an unpinned torch would pull a multi-GB CUDA build.
.venv/bin/python -m pip install -q "torch==2.13.0"
.venv/bin/python -m pip install -q -e ".[${1:-dev}]"
