#!/usr/bin/env python3
"""m55_count: exact instruction counts of the edge frame on the Cortex-M55, scalar vs Helium, per op.

Runs the firmware image firmware_edge_count.elf (cross/firmware/workload_count.cpp: T - 1 warm-up
frames, then one push_frame + infer on the scalar reference and again on Helium, a marker call
around every op) on qemu-system-arm's MPS3 AN547 with the armcount TCG plugin, joins the plugin's
counter snapshots with the labels the image prints at exit (semihosting), and reports per op and per
frame: all instructions and the MVE (Helium) ones, for both variants, measured in one session.

  m55_count.py --plugin armcount_plugin.so --elf firmware_edge_count.elf [--nm arm-none-eabi-nm]
               [--qemu qemu-system-arm] [--json FILE] [--work DIR] [--check]

The marker is given to the plugin by address (marker_addr, from nm): under qemu-system-arm a Thumb
function's entry does not resolve to its symbol. --check exits non-zero unless the report is sane
(the ctest). Counts are exact and deterministic: the same image gives the same numbers.
"""
import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile


def read_counts(path):
    """The plugin's output: a header naming the counters, one 'mark' line per marker call, 'end'."""
    marks, end = [], None
    with open(path) as f:
        header = f.readline().split()
        if header[:2] != ["armcount", "1"]:
            raise SystemExit(f"m55_count: {path} is not armcount plugin output")
        classes = header[header.index("counters") + 1:]
        for line in f:
            parts = line.split()
            if parts and parts[0] == "mark":
                marks.append(dict(zip(classes, map(int, parts[2:]))))
            elif parts and parts[0] == "end":
                end = dict(zip(classes, map(int, parts[1:])))
    if end is None:
        raise SystemExit(f"m55_count: {path} has no 'end' line (did the image exit normally?)")
    return marks


def read_labels(text):
    labels = []
    for line in text.splitlines():
        parts = line.split("\t")
        if parts[0] != "label":
            continue
        lab = {"variant": parts[1], "what": parts[2]}
        if parts[2] == "op":
            lab.update(plan=parts[3], index=int(parts[4]), name=parts[5], kind=parts[6])
        labels.append(lab)
    return labels


def join(marks, labels):
    """Per variant: each op's insns / mve (segment from its mark to the next), push_frame, infer."""
    out = {}
    phase = None
    for k in range(len(labels) - 1):
        lab = labels[k]
        seg = {c: marks[k + 1][c] - marks[k][c] for c in ("insns", "mve")}
        v = out.setdefault(lab["variant"], {"ops": {}, "order": [], "push_frame": {"insns": 0, "mve": 0},
                                            "infer": {"insns": 0, "mve": 0}})
        if lab["what"] == "push":
            phase = "push_frame"
        elif lab["what"] == "infer":
            phase = "infer"
        elif lab["what"] == "end":
            phase = None  # the image's code between variants
        if phase is None:
            continue
        for c in seg:
            v[phase][c] += seg[c]
        if lab["what"] == "op":
            key = (lab["plan"], lab["index"])
            if key not in v["ops"]:
                v["ops"][key] = {"plan": lab["plan"], "index": lab["index"], "name": lab["name"], "kind": lab["kind"],
                                 "insns": 0, "mve": 0}
                v["order"].append(key)
            for c in seg:
                v["ops"][key][c] += seg[c]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--elf", required=True)
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--json")
    ap.add_argument("--work")
    args = ap.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="m55_count_")
    os.makedirs(work, exist_ok=True)
    counts = os.path.join(work, "edge_count.counts")
    nm = subprocess.run([args.nm, args.elf], stdout=subprocess.PIPE, text=True, check=True).stdout
    marker = [l.split()[0] for l in nm.splitlines() if l.endswith(" sqhoi_armcount_mark")]
    if len(marker) != 1:
        raise SystemExit(f"m55_count: no single sqhoi_armcount_mark in {args.elf}")
    cmd = shlex.split(args.qemu) + ["-M", "mps3-an547", "-nographic", "-monitor", "none", "-serial", "none",
                                    "-semihosting-config", "enable=on,target=native",
                                    "-plugin", f"{os.path.abspath(args.plugin)},out={counts},marker_addr=0x{marker[0]}",
                                    "-kernel", args.elf]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    text = r.stdout + r.stderr  # semihosting writes to stderr
    if r.returncode != 0 or "checksum ok" not in text:
        raise SystemExit(f"m55_count: {' '.join(cmd)} failed ({r.returncode}):\n{text}")
    marks, labels = read_counts(counts), read_labels(text)
    if len(marks) != len(labels):
        raise SystemExit(f"m55_count: {len(marks)} marks counted but {len(labels)} labels printed")
    res = join(marks, labels)
    if "scalar" not in res or len(res) != 2:
        raise SystemExit(f"m55_count: expected the scalar and one SIMD variant, got {sorted(res)}")
    simd = next(v for v in res if v != "scalar")
    s, h = res["scalar"], res[simd]
    print(f"m55_count: edge package, one steady-state frame (push_frame + infer), scalar vs {simd}; exact counts")
    print(f"{'plan':5} {'#':>3} {'name':44} {'kind':12} {'scalar insns':>13} {simd + ' insns':>13} {'of which MVE':>12} "
          f"{'scalar/' + simd:>13}")
    rows = []
    for key in s["order"]:
        a, b = s["ops"][key], h["ops"][key]
        ratio = a["insns"] / b["insns"] if b["insns"] else float("nan")
        rows.append({**{k: a[k] for k in ("plan", "index", "name", "kind")}, "scalar_insns": a["insns"],
                     "scalar_mve": a["mve"], "simd_insns": b["insns"], "simd_mve": b["mve"]})
        print(f"{a['plan']:5} {a['index']:3d} {a['name'][:44]:44} {a['kind']:12} {a['insns']:13d} {b['insns']:13d} "
              f"{b['mve']:12d} {ratio:13.2f}")
    kinds = {}
    for row in rows:
        k = kinds.setdefault(row["kind"], {"scalar_insns": 0, "simd_insns": 0, "simd_mve": 0})
        for c in k:
            k[c] += row[c]
    print("per op kind:")
    for kind, k in sorted(kinds.items(), key=lambda kv: -kv[1]["scalar_insns"]):
        print(f"  {kind:12} scalar {k['scalar_insns']:13d}  {simd} {k['simd_insns']:13d} (MVE {k['simd_mve']:11d})  "
              f"ratio {k['scalar_insns'] / max(k['simd_insns'], 1):6.2f}")
    for ph in ("push_frame", "infer"):
        print(f"{ph}: scalar {s[ph]['insns']} (MVE {s[ph]['mve']}), {simd} {h[ph]['insns']} (MVE {h[ph]['mve']}), "
              f"ratio {s[ph]['insns'] / h[ph]['insns']:.2f}")
    fs = s["push_frame"]["insns"] + s["infer"]["insns"]
    fh = h["push_frame"]["insns"] + h["infer"]["insns"]
    mh = h["push_frame"]["mve"] + h["infer"]["mve"]
    ms = s["push_frame"]["mve"] + s["infer"]["mve"]
    print(f"frame (push_frame + infer): scalar {fs} instructions (MVE {ms}), {simd} {fh} (MVE {mh}), ratio {fs / fh:.2f}")
    if args.check:
        errors = []
        if fh <= 0 or fs <= 0:
            errors.append("no instructions counted")
        for variant, v in ((("scalar", s), (simd, h))):
            ops = sum(o["insns"] for o in v["ops"].values())
            if not 0 < ops <= v["push_frame"]["insns"] + v["infer"]["insns"]:
                errors.append(f"{variant}: ops {ops} do not fit the frame")
        for row in rows:
            if row["kind"] == "conv" and row["simd_mve"] == 0:
                errors.append(f"conv {row['name']} ran no MVE instruction on {simd}")
        if fh >= fs:
            errors.append(f"{simd} frame {fh} is not below the scalar frame {fs}")
        if errors:
            print("m55_count: check failed:\n  " + "\n  ".join(errors))
            return 1
        print("m55_count: check ok")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"variant": simd, "ops": rows, "scalar": {p: s[p] for p in ("push_frame", "infer")},
                       simd: {p: h[p] for p in ("push_frame", "infer")}, "frame": {"scalar": fs, simd: fh},
                       "command": " ".join(shlex.quote(c) for c in cmd)}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
