#!/usr/bin/env bash
# Builds the Debian package from the dev build, installs it with dpkg -i on this machine, and runs the
# installed programs: `rrf-trial paper` (the paper's Table-3 trials on the twin), an offscreen smoke run
# of the installed workbench, and rrf-simdrive's refusal without a CAN interface. Then removes it.
# Needs root (dpkg -i); scripts/test.sh runs it after the tests.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build/dev
[ -f "$build/CPackConfig.cmake" ] || { echo "package-test: configure and build the dev preset first" >&2; exit 1; }
cmake --build --preset dev --target rrf-workbench rrf-trial rrf-simdrive

rm -rf "$build/package" && mkdir -p "$build/package"
(cd "$build/package" && cpack --config ../CPackConfig.cmake -G DEB >/dev/null)
deb=$(ls "$build"/package/rrf-workbench_*.deb)
echo "== package: $deb ($(du -h "$deb" | cut -f1))"
dpkg-deb --info "$deb" | sed -n '/Package:/,/Description:/p'
dpkg-deb --contents "$deb" | awk '{print $6}' > "$build/package/contents.txt"
for f in ./usr/bin/rrf-workbench ./usr/bin/rrf-trial ./usr/bin/rrf-simdrive \
         ./usr/share/applications/rrf-workbench.desktop \
         ./usr/share/icons/hicolor/scalable/apps/rrf-workbench.svg \
         ./usr/share/rrf-workbench/resources/twin/default-twin.json \
         ./usr/share/rrf-workbench/resources/profiles/README.md \
         ./usr/share/doc/rrf-workbench/copyright; do
  grep -qx "$f" "$build/package/contents.txt" || { echo "package-test: $f missing from the package" >&2; exit 1; }
done

# The same layout from `cmake --install` (into a scratch prefix).
rm -rf "$build/install-check"
cmake --install "$build" --prefix "$build/install-check" >/dev/null
(cd "$build/install-check" && find . -type f | sed 's|^\./|./usr/|' | sort) > "$build/package/install.txt"
grep '^\./usr/.*[^/]$' "$build/package/contents.txt" | sort > "$build/package/deb-files.txt"
if ! diff -u "$build/package/install.txt" "$build/package/deb-files.txt"; then
  echo "package-test: cmake --install and the .deb lay out different files" >&2; exit 1
fi

export DEBIAN_FRONTEND=noninteractive
dpkg -i "$deb" || { apt-get install -y -f -qq >/dev/null; dpkg -i "$deb"; }
trap 'dpkg --purge rrf-workbench >/dev/null 2>&1 || true' EXIT

echo "== real-time group and limits"
getent group rrf-realtime >/dev/null || { echo "package-test: the postinst did not create the group rrf-realtime" >&2; exit 1; }
grep -q '^@rrf-realtime .*rtprio' /etc/security/limits.d/rrf-workbench.conf ||
  { echo "package-test: /etc/security/limits.d/rrf-workbench.conf is missing or has no rtprio line" >&2; exit 1; }

echo "== installed rrf-trial paper"
cd /tmp
/usr/bin/rrf-trial --version
/usr/bin/rrf-trial paper --trials 2 --duration 10 | tee /tmp/rrf-package-paper.txt
grep -q "RMSE" /tmp/rrf-package-paper.txt

echo "== installed rrf-workbench, offscreen smoke run"
QT_QPA_PLATFORM=offscreen /usr/bin/rrf-workbench --screenshot /tmp/rrf-package-shot.png --quit-after 2
test -s /tmp/rrf-package-shot.png
head -c 8 /tmp/rrf-package-shot.png | od -An -tx1 | grep -q "89 50 4e 47" || { echo "not a PNG" >&2; exit 1; }

echo "== installed rrf-simdrive without a CAN interface must refuse clearly"
if /usr/bin/rrf-simdrive --iface vcan0 --node 1 --quit-after 1 2>/tmp/rrf-simdrive.err; then
  echo "(rrf-simdrive ran: this machine has vcan0)"
else
  cat /tmp/rrf-simdrive.err
  test -s /tmp/rrf-simdrive.err
fi
echo "== package test passed"
