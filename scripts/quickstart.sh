#!/usr/bin/env bash
# Quick start 1: set up, build and run the default job into runs/quick.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build/g0lab study studies/quick.toml -o runs/quick
