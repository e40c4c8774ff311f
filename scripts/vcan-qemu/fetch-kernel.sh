#!/usr/bin/env bash
# Fetches Debian's standard kernel (the one with CAN as modules) and extracts vmlinuz plus the four CAN
# modules into a cache folder, so later runs reuse them. The kernel package's exact name moves with
# security updates, so it is resolved from the linux-image-amd64 metapackage's dependency at run time.
#
#   fetch-kernel.sh CACHE_DIR      -> prints the folder holding vmlinuz and modules/{can,can-raw,can-dev,vcan}.ko
set -euo pipefail

cache=${1:?usage: fetch-kernel.sh CACHE_DIR}
mkdir -p "$cache"
cache=$(cd "$cache" && pwd)

die() {
  echo "vcan-qemu: $*" >&2
  exit 1
}

resolve() { apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}'; }

pkg=$(resolve || true)
if [ -z "$pkg" ]; then
  echo "vcan-qemu: apt has no package lists yet; running apt-get update" >&2
  apt-get update -qq >&2 || true
  pkg=$(resolve || true)
fi
if [ -z "$pkg" ]; then
  # Offline, or no lists: fall back to a kernel fetched earlier, if any.
  cached=$(ls -d "$cache"/linux-image-*-amd64 2>/dev/null | sort -V | tail -1 || true)
  [ -n "$cached" ] || die "cannot resolve linux-image-amd64's kernel package (apt-cache depends failed) and no kernel is cached in $cache"
  echo "vcan-qemu: using the cached kernel $(basename "$cached") (could not resolve the current one)" >&2
  echo "$cached"
  exit 0
fi

out="$cache/$pkg"
if [ -f "$out/vmlinuz" ] && [ -f "$out/modules/vcan.ko" ]; then
  echo "$out"
  exit 0
fi

ver=${pkg#linux-image-}
work="$cache/download"
rm -rf "$work" && mkdir -p "$work"
echo "vcan-qemu: downloading $pkg (about 70 MB, once)" >&2
(cd "$work" && apt-get download -q "$pkg" >&2) || die "apt-get download $pkg failed (no network or no package repository?)"
deb=$(ls "$work"/*.deb 2>/dev/null | head -1)
[ -n "$deb" ] || die "apt-get download $pkg produced no .deb"

modroot="./lib/modules/$ver/kernel"
mods=("$modroot/net/can/can.ko" "$modroot/net/can/can-raw.ko" "$modroot/drivers/net/can/dev/can-dev.ko"
  "$modroot/drivers/net/can/vcan.ko")
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$work" "./boot/vmlinuz-$ver" "${mods[@]}" ||
  die "$pkg does not contain vmlinuz-$ver and the CAN modules (${mods[*]##*/}); was a cloud kernel picked?"

rm -rf "$out" && mkdir -p "$out/modules"
cp "$work/boot/vmlinuz-$ver" "$out/vmlinuz"
for m in "${mods[@]}"; do cp "$work/$m" "$out/modules/"; done
rm -rf "$work"
echo "$out"
