#!/usr/bin/env bash
# Builds the guest's initramfs: busybox-static, the CAN modules, /init, the guest test list, and the given
# binaries with every shared library they need (from ldd, copied to the same absolute paths).
#
#   build-initramfs.sh OUT.cpio.gz KERNEL_DIR BINARY...
#
# BINARY is a path, or a name looked up in PATH (e.g. candump). Binaries land in /opt/rrf/bin in the guest,
# which is on the guest's PATH. Debug info is stripped from the copies (the originals are untouched).
# RRF_VCAN_GUEST_TESTS replaces guest-tests.sh with another script (to try a test list out).
set -euo pipefail

out=${1:?usage: build-initramfs.sh OUT.cpio.gz KERNEL_DIR BINARY...}
kernel_dir=${2:?kernel dir}
shift 2
here=$(cd "$(dirname "$0")" && pwd)

die() {
  echo "vcan-qemu: $*" >&2
  exit 1
}

busybox=$(command -v busybox || true)
[ -n "$busybox" ] || die "busybox is missing (apt-get install busybox-static)"
# The guest has no libc of its own for busybox: it must be the static build.
if command -v file >/dev/null; then
  file -L "$busybox" | grep -q "statically linked" || die "$busybox is not statically linked (apt-get install busybox-static)"
fi
command -v cpio >/dev/null || die "cpio is missing (apt-get install cpio)"

stage=$(mktemp -d "${TMPDIR:-/tmp}/rrf-initramfs.XXXXXX")
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,dev,proc,sys,tmp,etc,lib/modules/can,opt/rrf/bin}
cp "$busybox" "$stage/bin/busybox"
ln -s busybox "$stage/bin/sh"
cp "$kernel_dir"/modules/*.ko "$stage/lib/modules/can/"
cp "$here/guest-init.sh" "$stage/init"
cp "${RRF_VCAN_GUEST_TESTS:-$here/guest-tests.sh}" "$stage/opt/rrf/guest-tests.sh"
chmod +x "$stage/init" "$stage/opt/rrf/guest-tests.sh"

copy_with_libs() {
  local src=$1 dest_dir=$2
  cp -L "$src" "$dest_dir/"
  local copy="$dest_dir/$(basename "$src")"
  chmod u+w "$copy"
  strip --strip-debug "$copy" 2>/dev/null || true
  # ldd prints "name => /path (addr)" and "/lib64/ld-linux-x86-64.so.2 (addr)".
  { ldd "$src" 2>/dev/null || true; } | awk '{for (i = 1; i <= NF; i++) if ($i ~ /^\//) print $i}' | while read -r lib; do
    [ -e "$stage$lib" ] && continue
    mkdir -p "$stage$(dirname "$lib")"
    cp -L "$lib" "$stage$lib"
  done
}

for b in "$@"; do
  path=$b
  [ -f "$path" ] || path=$(command -v "$b" || true)
  [ -n "$path" ] && [ -f "$path" ] || die "binary '$b' not found (a path, or a name in PATH)"
  copy_with_libs "$path" "$stage/opt/rrf/bin"
done

mkdir -p "$(dirname "$out")"
(cd "$stage" && find . -print0 | cpio --null -o -H newc --quiet) | gzip -1 >"$out"
