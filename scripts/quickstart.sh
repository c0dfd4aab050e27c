#!/usr/bin/env bash
# Quick start 1: set up, build and run the default job into runs/quick.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh g0lab
# Exit 3: the study ran and its report is written, but some specimens failed (listed there).
status=0
build/g0lab study studies/quick.toml -o runs/quick || status=$?
if ((status == 3)); then
  echo "quickstart: the report lists the specimens that failed: runs/quick/report.html"
elif ((status != 0)); then
  exit "$status"
fi
