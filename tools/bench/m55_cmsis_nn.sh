#!/usr/bin/env bash
# sqhoi vs CMSIS-NN on the Cortex-M55 by exact instruction count: the edge
# backbone's 20 convs (tools/bench/peers/m55_cmsis_nn.cpp) through sqhoi's
# Helium conv and CMSIS-NN's arm_convolve_wrapper_s8 (its MVE kernels), on
# qemu-system-arm mps3-an547 under the armcount plugin. A benchmark peer
# only: CMSIS-NN is built here, outside the project, never part of its build
# or CI (docs/performance.md, "Cortex-M55").
#   CMSIS_NN_DIR=<a CMSIS-NN checkout> bash tools/bench/m55_cmsis_nn.sh [build/cortex-m] [work dir]
# (git clone https://github.com/ARM-software/CMSIS-NN). Needs the cortex-m
# preset built (cmake --build --preset cortex-m: libsqhoi_kernels.a and the
# armcount plugin).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$here/build/cortex-m}" && pwd)
work=${2:-$(mktemp -d /tmp/m55_cmsis_nn.XXXXXX)}
: "${CMSIS_NN_DIR:?set CMSIS_NN_DIR to a CMSIS-NN checkout}"
plugin=$build/tools/bench/armcount/armcount_plugin.so
kernels=$build/kernels/libsqhoi_kernels.a
for f in "$plugin" "$kernels"; do [[ -f $f ]] || { echo "m55_cmsis_nn: $f missing (build the cortex-m preset)" >&2; exit 1; }; done
mkdir -p "$work/cmsis"
flags=(-mcpu=cortex-m55 -mfloat-abi=hard -mthumb -O3 -ffunction-sections -fdata-sections)

# CMSIS-NN's int8 convolutions and their support functions, as its own CMake would build them for the M55.
objs=()
for f in "$CMSIS_NN_DIR"/Source/ConvolutionFunctions/*_s8*.c "$CMSIS_NN_DIR"/Source/NNSupportFunctions/*.c; do
  case $f in *f16*|*f32*|*flt*) continue ;; esac
  o=$work/cmsis/$(basename "$f" .c).o
  arm-none-eabi-gcc "${flags[@]}" -I"$CMSIS_NN_DIR"/Include -c "$f" -o "$o"
  objs+=("$o")
done
arm-none-eabi-ar rcs "$work/libcmsis-nn.a" "${objs[@]}"

sed -e 's/@SQHOI_WEIGHTS_REGION@/ITCM/' -e 's/@SQHOI_FRAMES_REGION@/ITCM/' -e 's/@SQHOI_ARENA_REGION@/DTCM/' \
  "$here/cross/board/mps3_an547.ld.in" > "$work/m55.ld"
arm-none-eabi-gcc "${flags[@]}" -c "$here/cross/board/mps3_an547.c" -o "$work/board.o"
arm-none-eabi-g++ "${flags[@]}" -std=c++20 -fno-exceptions -fno-rtti -fno-threadsafe-statics -I"$here" \
  -I"$CMSIS_NN_DIR"/Include -c "$here/tools/bench/peers/m55_cmsis_nn.cpp" -o "$work/main.o"
arm-none-eabi-g++ "${flags[@]}" --specs=nano.specs --specs=nosys.specs -nostartfiles -T "$work/m55.ld" \
  -Wl,--gc-sections -Wl,--no-warn-rwx-segments "$work/main.o" "$work/board.o" "$kernels" "$work/libcmsis-nn.a" \
  -o "$work/m55_cmsis_nn.elf"

marker=$(arm-none-eabi-nm "$work/m55_cmsis_nn.elf" | awk '$3 == "sqhoi_armcount_mark" {print $1}')
qemu-system-arm -M mps3-an547 -nographic -monitor none -serial none -semihosting-config enable=on,target=native \
  -plugin "$plugin,out=$work/counts,marker_addr=0x$marker" -kernel "$work/m55_cmsis_nn.elf" 2> "$work/labels" ||
  { cat "$work/labels" >&2; exit 1; }
python3 "$here/tools/bench/peers/m55_cmsis_nn_table.py" "$work/counts" "$work/labels"
