#!/usr/bin/env python3
"""The table of tools/bench/m55_cmsis_nn.sh: per conv, the instructions (and MVE instructions) of
sqhoi's call and of CMSIS-NN's, from the armcount plugin's marks (4 per conv: sqhoi from mark 4i to
4i+1, CMSIS-NN from 4i+2 to 4i+3), and CMSIS-NN / sqhoi.
  m55_cmsis_nn_table.py COUNTS LABELS"""
import sys


def main(counts_path, labels_path):
    with open(counts_path) as f:
        header = f.readline().split()
        classes = header[header.index("counters") + 1:]
        marks = [dict(zip(classes, map(int, l.split()[2:]))) for l in f if l.startswith("mark ")]
    with open(labels_path) as f:
        convs = [l.rstrip("\n").split("\t")[1:] for l in f if l.startswith("conv\t")]
    if len(marks) != 4 * len(convs):
        raise SystemExit(f"m55_cmsis_nn: {len(marks)} marks for {len(convs)} convs (4 each expected)")
    print(f"{'conv':22} {'MACs':>9} {'sqhoi insns':>12} {'(MVE)':>10} {'CMSIS-NN insns':>14} {'(MVE)':>10} "
          f"{'CMSIS/sqhoi':>11} outputs")
    total = {"sqhoi": 0, "cmsis": 0, "macs": 0}
    for i, (name, macs, verdict) in enumerate(convs):
        m = marks[4 * i:4 * i + 4]
        sq = {c: m[1][c] - m[0][c] for c in ("insns", "mve")}
        cm = {c: m[3][c] - m[2][c] for c in ("insns", "mve")}
        total["sqhoi"] += sq["insns"]
        total["cmsis"] += cm["insns"]
        total["macs"] += int(macs)
        print(f"{name:22} {int(macs):9d} {sq['insns']:12d} {sq['mve']:10d} {cm['insns']:14d} {cm['mve']:10d} "
              f"{cm['insns'] / sq['insns']:11.2f} {verdict}")
    print(f"{'total':22} {total['macs']:9d} {total['sqhoi']:12d} {'':10} {total['cmsis']:14d} {'':10} "
          f"{total['cmsis'] / total['sqhoi']:11.2f}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
