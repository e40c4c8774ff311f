#!/bin/sh
# rrf-simdrive as a separate process on vcan0, driven by can-utils alone (cansend as a scripted master,
# candump -L as a third-party observer): SDO reads and an abort, the PDO remap, NMT start, the CiA 402
# enable sequence over RPDO1 + SYNC, CST mode display, reset node. Runs inside the vcan guest:
#   RRF_VCAN_GUEST_TESTS=app/rrf-simdrive/vcan-smoke.sh bash scripts/vcan-qemu/run.sh BUILD_DIR \
#     BUILD_DIR/app/rrf-simdrive/rrf-simdrive
# (or call it from guest-tests.sh as a step). Exits non-zero when a check fails.
candump -L vcan0 > /tmp/dump.log &
dump=$!
rrf-simdrive --iface vcan0 --node 2 --quit-after 20 2> /tmp/sim.log &
sim=$!
sleep 1
cansend vcan0 602#4000100000000000   # read 0x1000
cansend vcan0 602#4002650000000000   # read 0x6502
cansend vcan0 602#2B17100014000000   # 0x1017 = 20 ms
cansend vcan0 602#2F6060000A000000   # 0x6060 = 10
cansend vcan0 602#2300200000000000   # no object -> abort
# remap RPDO1 to layout B (cw, torque, vmax), as the master does
for f in 2300140102020080 2F00160000000000 2300160110004060 2300160210007160 2300160320008060 \
         2F00160003000000 2F00140201000000 2300140102020000; do
  cansend vcan0 602#$f
  sleep 0.02
done
cansend vcan0 000#0102               # start
for cw in 0600 0700 0F00 0F00 0F00; do
  cansend vcan0 202#${cw}C800B80B0000   # cw, torque 200, vmax 3000 rpm
  cansend vcan0 080#
  sleep 0.05
done
i=0
while [ $i -lt 20 ]; do
  cansend vcan0 202#0F00C800B80B0000
  cansend vcan0 080#
  i=$((i+1))
done
sleep 0.2
cansend vcan0 602#4041600000000000   # statusword
cansend vcan0 602#4061600000000000   # mode display
cansend vcan0 000#8102               # reset node
sleep 0.3
kill -INT $sim
wait $sim
echo "simdrive exit: $?"
kill $dump
echo "--- rrf-simdrive stderr"; cat /tmp/sim.log
echo "--- candump (non-master frames)"; grep -v -E ' (602|202|080|000|702)#' /tmp/dump.log | tail -40
fail=0
check() {
  if grep -q "$2" /tmp/dump.log; then echo "CHECK ok: $1"; else echo "CHECK FAILED: $1 (no $2)"; fail=1; fi
}
check "device type 0x00020192" '582#4300100092010200'
check "0x6502 = CST|PT" '582#4302650008020000'
check "abort 0x06020000 for 0x2000" '582#8000200000000206'
check "boot-up" '702#00'
check "heartbeat operational" '702#05'
check "statusword operation enabled + CST bit 12" '582#4B41600037120000'
check "mode display 10" '582#4F6160000A000000'
grep -q 'stopping (signal)' /tmp/sim.log || { echo "CHECK FAILED: no clean exit on SIGINT"; fail=1; }
exit $fail
