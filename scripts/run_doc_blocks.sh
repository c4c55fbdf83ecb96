#!/usr/bin/env bash
# Docs that cannot rot: runs every ```sh block of a Markdown file exactly as
# written, in order, each with `bash -euo pipefail`, in a fresh working
# directory where `sqhoi` is this checkout (the docs write their commands from
# the directory that holds the sqhoi checkout). Every ```cmake block must be a
# verbatim excerpt (consecutive whole lines) of one of the CMake files of
# `--cmake-sources` (the project the sh blocks build), so a snippet cannot
# drift from the code that runs. Every fenced block must name its language
# (```text for sample output), so no command block escapes by having none.
# Fails on the first failing block, or if the file has no sh block at all. Builds use 2 jobs (CMAKE_BUILD_PARALLEL_LEVEL).
# Usage: bash scripts/run_doc_blocks.sh <file.md> <work dir> [--cmake-sources <file>...]
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -ge 2 ] || { echo "usage: run_doc_blocks.sh <file.md> <work dir> [--cmake-sources <file>...]" >&2; exit 2; }
doc="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
work="$2"
shift 2
cmake_sources=()
if [ $# -gt 0 ]; then
  [ "$1" = "--cmake-sources" ] || { echo "run_doc_blocks: unknown argument '$1'" >&2; exit 2; }
  shift
  for f in "$@"; do cmake_sources+=("$(cd "$(dirname "$f")" && pwd)/$(basename "$f")"); done
fi
[ -f "$doc" ] || { echo "run_doc_blocks: no file $doc" >&2; exit 2; }

rm -rf "$work"
mkdir -p "$work/blocks"
work="$(cd "$work" && pwd)"
ln -s "$repo" "$work/sqhoi"

# Split the fenced blocks into files: blocks/NN.sh and blocks/NN.cmake (line of the fence in .line).
awk -v dir="$work/blocks" '
  /^```/ {
    if (inside) { inside = 0; close(file); next }
    if (other) { other = 0; next }
    lang = substr($0, 4); gsub(/[ \t]/, "", lang)
    if (lang == "") { printf "%d\n", NR >> (dir "/unnamed") }
    if (lang == "sh" || lang == "cmake") {
      n++; file = sprintf("%s/%02d.%s", dir, n, lang); inside = 1
      printf "%d\n", NR > (file ".line"); close(file ".line")
      printf "" > file
    } else { other = 1 }
    next
  }
  inside { print >> file }
' "$doc"

if [ -e "$work/blocks/unnamed" ]; then
  echo "run_doc_blocks: fenced blocks without a language at $doc lines: $(tr '\n' ' ' < "$work/blocks/unnamed")" >&2
  echo "  (sh: a command block, run here; cmake: an excerpt, checked; text: output, not run)" >&2
  exit 1
fi
sh_blocks=0
for block in "$work"/blocks/*.cmake; do
  [ -e "$block" ] || continue
  line=$(cat "$block.line")
  found=""
  for src in "${cmake_sources[@]}"; do
    if python3 - "$block" "$src" <<'EOF'
import sys
block = open(sys.argv[1]).read().splitlines()
src = open(sys.argv[2]).read().splitlines()
n = len(block)
sys.exit(0 if n and any(src[i:i + n] == block for i in range(len(src) - n + 1)) else 1)
EOF
    then found="$src"; break; fi
  done
  if [ -z "$found" ]; then
    echo "run_doc_blocks: the cmake block at $doc:$line is not a verbatim excerpt of: ${cmake_sources[*]:-(no --cmake-sources)}" >&2
    cat "$block" >&2
    exit 1
  fi
  echo "== $doc:$line: cmake block found verbatim in $found"
done

export CMAKE_BUILD_PARALLEL_LEVEL=2
for block in "$work"/blocks/*.sh; do
  [ -e "$block" ] || continue
  sh_blocks=$((sh_blocks + 1))
  line=$(cat "$block.line")
  echo "== $doc:$line: running in $work:"
  sed 's/^/   | /' "$block"
  start=$(date +%s)
  if ! (cd "$work" && bash -euo pipefail "$block"); then
    echo "run_doc_blocks: the sh block at $doc:$line failed" >&2
    exit 1
  fi
  echo "== $doc:$line: ok ($(( $(date +%s) - start )) s)"
done
if [ "$sh_blocks" -eq 0 ]; then
  echo "run_doc_blocks: $doc has no sh block" >&2
  exit 1
fi
echo "== $doc: all $sh_blocks sh blocks ran"
