#!/usr/bin/env bash
# Sets up, builds and launches RRF Workbench against the digital twin (the default rig).
# Without a display (no DISPLAY / WAYLAND_DISPLAY) it says so and runs the paper reproduction headless
# instead: both controllers, 9 trials each, the paper's sine and gains (Table 3).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup-deps.sh
cmake --preset dev >/dev/null
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  cmake --build --preset dev --target rrf-workbench
  exec ./build/dev/app/rrf-workbench "$@"
fi
echo "launch: no display found (DISPLAY and WAYLAND_DISPLAY are unset): running the paper reproduction headless;"
echo "        on a desktop this command opens the workbench (./build/dev/app/rrf-workbench)."
cmake --build --preset dev --target rrf-trial
exec ./build/dev/app/rrf-trial paper
