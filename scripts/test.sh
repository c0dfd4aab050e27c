#!/usr/bin/env bash
# Quick start 2: set up, build and run the whole test suite (C++ and the plotting scripts).
set -euo pipefail
cd "$(dirname "$0")/.."
# The cluster test starts a one-node Slurm from Debian's packages (scripts/slurm-local.sh); the
# report tests open report.html in Debian's headless Chromium.
G0LAB_WERROR=ON G0LAB_EXTRA_PACKAGES="slurm-wlm munge chromium-headless-shell" scripts/setup.sh
(cd build && OMP_NUM_THREADS=2 ctest --output-on-failure -j 1)
if [[ -d tests/plots ]] && ls tests/plots/test_*.py >/dev/null 2>&1; then
  G0LAB_REQUIRE_BROWSER=1 /usr/bin/python3 -m unittest discover -s tests/plots -p "test_*.py"
fi
