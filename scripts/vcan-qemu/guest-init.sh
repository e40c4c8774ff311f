#!/bin/sh
# /init of the vcan guest: mounts, loads the CAN modules, creates vcan0 (up) and vcan1 (down, for the
# "interface down" test), runs /opt/rrf/guest-tests.sh, prints the marker line and tells qemu the result
# through isa-debug-exit (port 0xf4: qemu exits with (value << 1) | 1, so 0 -> 1 = pass, 1 -> 3 = fail).
/bin/busybox --install -s /bin
export PATH=/opt/rrf/bin:/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mount -t tmpfs tmpfs /tmp
export TMPDIR=/tmp HOME=/tmp

finish() {
  if [ "$1" -eq 0 ]; then echo "RRF-VCAN-RESULT: PASS"; else echo "RRF-VCAN-RESULT: FAIL ($2)"; fi
  printf "\\$(printf '%03o' "$1")" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
  poweroff -f
}

for m in can can-raw can-dev vcan; do
  insmod /lib/modules/can/$m.ko || finish 1 "insmod $m.ko failed"
done
ip link add dev vcan0 type vcan && ip link set up vcan0 || finish 1 "cannot create vcan0"
ip link add dev vcan1 type vcan || finish 1 "cannot create vcan1"
echo "guest: $(uname -r), CAN modules loaded, vcan0 up"

sh /opt/rrf/guest-tests.sh
rc=$?
[ $rc -eq 0 ] && finish 0 "" || finish 1 "guest-tests.sh exit code $rc"
