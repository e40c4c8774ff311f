#!/bin/sh
# The tests run inside the vcan guest (scripts/vcan-qemu/run.sh), on a real kernel with vcan0 up and vcan1
# down. Every binary given to the initramfs builder is on PATH (/opt/rrf/bin); /tmp is writable.
# Add a test as one more `step` line; a failing step fails the stage (all steps still run).
#
# To add a binary: list it in RRF_VCAN_EXTRA_BINARIES (or pass it to run.sh after the build dir), e.g.
#   RRF_VCAN_EXTRA_BINARIES="build/dev/app/rrf-simdrive build/dev/app/rrf-trial" bash scripts/vcan-qemu/run.sh build/dev
failed=0
step() {
  name=$1
  shift
  echo "== guest step: $name"
  if "$@"; then echo "== guest step passed: $name"; else
    echo "== guest step FAILED: $name (exit $?)"
    failed=1
  fi
}

# The SocketCAN backend on a real kernel (these tests skip on hosts without AF_CAN).
step "SocketCAN backend" rrf_hw_tests --gtest_filter='SocketCan*:-SocketCanTools.*'
# can-utils as a third-party peer: canplayer replays a log we wrote onto vcan0 while candump -L records
# it (the recorded frames must equal ours); cansend reaches our socket and candump hears our sends.
# Tests in rrf_hw_tests drive the tools.
step "can-utils peer: canplayer/candump round trip, cansend" rrf_hw_tests --gtest_filter='SocketCanTools.*'

# --- hook: separate processes on vcan0 (CANopen master <-> simulated drives) ---
# When rrf-simdrive and a master binary are in the initramfs, start the drives in the background and run
# the master against them, e.g.:
#   rrf-simdrive --iface vcan0 --node 1 & d1=$!
#   rrf-simdrive --iface vcan0 --node 2 & d2=$!
#   candump -L vcan0 > /tmp/bringup.log & dump=$!        # can-utils as a third-party peer
#   step "bring-up and closed loop over vcan0" rrf-trial run --bus socketcan --iface vcan0 ...
#   kill $d1 $d2 $dump
if command -v rrf-simdrive >/dev/null 2>&1; then
  echo "== note: rrf-simdrive is present; add its steps above this line"
fi

exit $failed
