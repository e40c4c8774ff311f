#!/usr/bin/env bash
# Sets up, builds and launches RRF Workbench against the digital twin. Until the GUI lands this runs
# the paper reproduction: both controllers, 9 trials each, the paper's sine and gains (Table 3).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup-deps.sh
cmake --preset dev >/dev/null
cmake --build --preset dev --target rrf-trial
exec ./build/dev/app/rrf-trial paper "$@"
