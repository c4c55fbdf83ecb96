#!/usr/bin/env bash
# sqhoi vs XNNPACK on ARM, by exact instruction counts (docs/performance.md, "ARM"):
# the 20 int8 convs of ResNet-18 at 256x256 (the shapes of peers.sh and
# sqhoi-kernels-bench) and the edge package's backbone convs, each run through
# XNNPACK (Debian libxnnpack-dev:arm64, qs8 per-channel operators) and through
# sqhoi's conv kernels (kernels::Conv2dPacked over the active variant's packed filter, as codegen ships it; the aarch64 preset's libsqhoi_kernels.a),
# under qemu-aarch64 with the armcount plugin (tools/bench/armcount). Prints the
# table (peer / sqhoi instructions per conv and in total) and writes
# OUT/arm_peers.{md,json}. A few minutes; not part of the build or CI.
#
#   bash tools/bench/arm_peers.sh [--build DIR] [--out DIR]
# Fetches libxnnpack-dev:arm64 with apt-get download and unpacks it under OUT (installs nothing).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$root/build/aarch64
out=
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n 2,12p "$0"; exit 0 ;;
    *) echo "arm_peers.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
out=${out:-$build/arm_peers}
mkdir -p "$out"
python=/usr/bin/python3
qemu=(qemu-aarch64 -cpu max -L /usr/aarch64-linux-gnu)

echo "== arm_peers.sh: XNNPACK for arm64, unpacked into $out/xnnpack-root"
# Not installed: Debian 12's libxnnpack0 is not multi-arch, so installing the arm64 one removes the
# amd64 one and python3-torch with it. apt-get download + dpkg-deb -x leave the system alone.
xroot=$out/xnnpack-root
if [ ! -f "$xroot/usr/include/xnnpack.h" ]; then
  dpkg --print-foreign-architectures | grep -qx arm64 || { dpkg --add-architecture arm64 && apt-get update -q; }
  mkdir -p "$out/debs" "$xroot"
  (cd "$out/debs" && apt-get download libxnnpack-dev:arm64 libxnnpack0:arm64 libpthreadpool-dev:arm64 libpthreadpool0:arm64 libcpuinfo0:arm64)
  for deb in "$out"/debs/*_arm64.deb; do dpkg-deb -x "$deb" "$xroot"; done
fi
xlib=$xroot/usr/lib/aarch64-linux-gnu

echo "== arm_peers.sh: the aarch64 build (driver, plugin, kernels)"
if [ ! -f "$build/build.ninja" ]; then
  (cd "$root" && cmake --preset aarch64 >/dev/null)
fi
cmake --build "$build" -j 2 --target sqhoi-armcount-driver sqhoi_armcount_plugin sqhoi_kernels > "$out/build.log" 2>&1 \
  || { tail -30 "$out/build.log" >&2; echo "arm_peers.sh: build failed (log: $out/build.log)" >&2; exit 1; }
plugin=$build/tools/bench/armcount/armcount_plugin.so

echo "== arm_peers.sh: edge package counts (armcount), for its conv shapes"
"$python" "$root/tools/bench/armcount/armcount.py" --driver "$build/tools/bench/armcount/sqhoi-armcount-driver" \
  --plugin "$plugin" --model edge --json "$out/edge_armcount.json" --work "$out/work" > "$out/edge_armcount.txt"
"$python" "$root/tools/bench/peers/arm_peers_table.py" shapes --edge-json "$out/edge_armcount.json" --out "$out"

echo "== arm_peers.sh: the conv program (aarch64-linux-gnu-g++, XNNPACK + sqhoi kernels)"
aarch64-linux-gnu-g++ -O2 -std=c++20 -march=armv8.2-a+dotprod -I"$root" -isystem "$xroot/usr/include" \
  -o "$out/arm_convs" "$root/tools/bench/peers/arm_convs.cpp" "$build/kernels/libsqhoi_kernels.a" \
  -L"$xlib" -Wl,-rpath-link,"$xlib" -lXNNPACK

for set in resnet18 edge; do
  for impl in xnnpack sqhoi; do
    echo "== arm_peers.sh: $set convs through $impl"
    "${qemu[@]}" -E LD_LIBRARY_PATH="$xlib" -plugin "$plugin,out=$out/$set.$impl.counts" "$out/arm_convs" --impl "$impl" \
      --shapes "$out/$set.shapes" --labels "$out/$set.$impl.labels"
  done
done

echo "== arm_peers.sh: table"
"$python" "$root/tools/bench/peers/arm_peers_table.py" table --out "$out" --command "bash tools/bench/arm_peers.sh"
echo "arm_peers.sh: wrote $out/arm_peers.md and $out/arm_peers.json"
