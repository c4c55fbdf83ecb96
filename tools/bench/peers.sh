#!/usr/bin/env bash
# sqhoi vs its peers, single thread, on this machine, in one go (about 1-2 minutes
# once build/release has the paper package):
#   sqhoi-bench --model paper (backbone = push_frame, temporal = infer with T frames),
#   oneDNN 2.6: the 20 ResNet-18 int8 convs (VNNI-capped and unrestricted),
#   PyTorch 1.13: int8 backbone (onednn, qnnpack), fp32 channels_last, temporal fp32 / dynamic int8,
#   OpenCV DNN 4.6: fp32 and int8 backbone from an ONNX export,
# then prints the ratio table (peer / sqhoi) and writes OUT/peers.{md,json}.
#
#   bash tools/bench/peers.sh [--out DIR] [--build DIR] [--frames N] [--runs N]
# Installs the peer packages (scripts/setup.sh --peers; apt, idempotent). Not part of the build or tests.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$root/build/release
out=
frames=20
runs=15
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    -h|--help) sed -n 2,11p "$0"; exit 0 ;;
    *) echo "peers.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for n in "$frames" "$runs"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "peers.sh: --frames and --runs need positive integers, got '$n'" >&2; exit 2; }
done
out=${out:-$build/peers}
mkdir -p "$out"
python=/usr/bin/python3

echo "== peers.sh: packages"
bash "$root/scripts/setup.sh" --peers

# One thread everywhere: OpenMP (oneDNN, PyTorch), OpenBLAS, and in-process setters in the Python peers.
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

echo "== peers.sh: sqhoi-bench (paper package)"
if [ ! -f "$build/build.ninja" ]; then
  (cd "$root" && cmake --preset release >/dev/null)
fi
if ! cmake --build "$build" -j 2 --target sqhoi-bench > "$out/build.log" 2>&1; then
  tail -30 "$out/build.log" >&2
  echo "peers.sh: building sqhoi-bench failed (log: $out/build.log)" >&2
  exit 1
fi
bench=$build/tools/bench/sqhoi_bench/sqhoi-bench
# --warmup 128 fills the ring, so every timed infer runs the full T = 128 clip like the peers.
"$bench" --model paper --warmup 128 --frames "$frames" --quiet --json "$out/sqhoi.json"

echo "== peers.sh: oneDNN (20 ResNet-18 int8 convs)"
runs_dnnl=$((runs * 2))
if g++ -O2 -std=c++17 -o "$out/onednn_resnet18_convs" "$root/tools/bench/peers/onednn_resnet18_convs.cpp" -ldnnl; then
  ONEDNN_MAX_CPU_ISA=AVX512_CORE_VNNI "$out/onednn_resnet18_convs" "$runs_dnnl" > "$out/onednn_vnni.json" \
    || echo '{"error": "oneDNN VNNI-capped run failed"}' > "$out/onednn_vnni.json"
  env -u ONEDNN_MAX_CPU_ISA "$out/onednn_resnet18_convs" "$runs_dnnl" > "$out/onednn_unrestricted.json" \
    || echo '{"error": "oneDNN unrestricted run failed"}' > "$out/onednn_unrestricted.json"
else
  for f in vnni unrestricted; do echo '{"error": "cannot compile the oneDNN peer (libdnnl-dev?)"}' > "$out/onednn_$f.json"; done
fi
cat "$out/onednn_vnni.json" "$out/onednn_unrestricted.json"

echo "== peers.sh: PyTorch and OpenCV DNN"
# Debian's default libblas.so.3 is the netlib reference (PyTorch fp32 Linears 30x slower);
# use OpenBLAS (serial) for this process only when it is installed.
openblas=/usr/lib/x86_64-linux-gnu/openblas-serial
blas_env=()
if [ -f "$openblas/libblas.so.3" ]; then
  blas_env=(LD_LIBRARY_PATH="$openblas${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" SQHOI_PEERS_BLAS=openblas-serial)
fi
env "${blas_env[@]}" "$python" "$root/tools/bench/peers/python_peers.py" --runs "$runs" --out "$out/python.json" \
  2> "$out/python.log" >/dev/null || echo "peers.sh: python peers failed (see $out/python.log)" >&2
grep '^  [a-z]' "$out/python.log" | cut -c1-160 || true

echo "== peers.sh: table"
"$python" "$root/tools/bench/peers/peers_table.py" --dir "$out" --command "bash tools/bench/peers.sh"
echo "peers.sh: wrote $out/peers.md and $out/peers.json"
