#!/usr/bin/env python3
"""armcount: exact ARM instruction counts of sqhoi's packages, per package and per layer.

Runs sqhoi-armcount-driver (the guest: push_frame + infer with a marker call around every op)
under qemu-aarch64 with armcount_plugin.so (the counter), joins the plugin's counter snapshots
with the driver's labels by mark index, and prints per layer: instructions, sdot / smmla
instructions, the ideal count (MACs / 16 for sdot, MACs / 32 for smmla) and the ratios.

  armcount.py --driver D --plugin P [--qemu "qemu-aarch64 -cpu max -L /usr/aarch64-linux-gnu"]
              [--model edge ...] [--frames N] [--json FILE] [--mca] [--check] [--work DIR]

--mca adds llvm-mca-14 estimates (tools/bench/armcount/mca.py). --check exits non-zero unless the
report is sane (the ctest). Counts are deterministic: the same build gives the same numbers.
"""
import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile

CLASSES = ["insns", "sdot", "smmla", "mve", "fp"]


def read_counts(path):
    """The plugin's output: header, one 'mark' line per marker call, 'end', and with profile=on
    a 'blocks' line after each mark (blocks run since the previous mark) and 'block' lines."""
    marks, blocks_after, blocks, end = [], [], {}, None
    with open(path) as f:
        header = f.readline().split()
        if header[:2] != ["armcount", "1"]:
            raise SystemExit(f"armcount: {path} is not armcount plugin output")
        classes = header[header.index("counters") + 1:]
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "mark":
                marks.append(dict(zip(classes, map(int, parts[2:]))))
            elif parts[0] == "blocks":
                blocks_after.append({int(k): int(v) for k, v in (p.split(":") for p in parts[1:])})
            elif parts[0] == "end":
                end = dict(zip(classes, map(int, parts[1:])))
            elif parts[0] == "block":
                blocks[int(parts[1])] = {"vaddr": int(parts[2], 16), "insns": int(parts[3]), "symbol": parts[4],
                                         "bytes": parts[5] if len(parts) > 5 else ""}
    if end is None:
        raise SystemExit(f"armcount: {path} has no 'end' line (did the guest exit normally?)")
    return marks, blocks_after, blocks, end


def read_labels(path):
    meta, labels = {}, []
    with open(path) as f:
        for line in f:
            parts = line.rstrip("\n").split("\t")
            if parts[0] != "mark":
                meta[parts[0]] = parts[1]
                continue
            if parts[1] == "op":
                labels.append({"what": "op", "frame": int(parts[2]), "plan": parts[3], "index": int(parts[4]),
                               "name": parts[5], "kind": parts[6], "macs": int(parts[7]), "input": parts[8], "conv": parts[9]})
            else:
                labels.append({"what": parts[1], "frame": int(parts[2])})
    return meta, labels


def diff(a, b):
    return {c: b[c] - a[c] for c in CLASSES}


def add(a, b):
    return {c: a.get(c, 0) + b[c] for c in CLASSES}


def zero():
    return {c: 0 for c in CLASSES}


def run_package(args, model, work):
    counts = os.path.join(work, f"{model}.counts")
    labels = os.path.join(work, f"{model}.labels")
    plugin_args = f"{os.path.abspath(args.plugin)},out={counts}" + (",profile=on" if args.mca else "")
    cmd = shlex.split(args.qemu) + ["-plugin", plugin_args, args.driver, "--model", model,
                                    "--frames", str(args.frames), "--labels", labels]
    if args.warmup is not None:
        cmd += ["--warmup", str(args.warmup)]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise SystemExit(f"armcount: {' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}{r.stderr}")
    marks, blocks_after, blocks, end = read_counts(counts)
    meta, labs = read_labels(labels)
    if len(marks) != len(labs):
        raise SystemExit(f"armcount: {len(marks)} marks counted but {len(labs)} labels written "
                         f"(is the marker symbol sqhoi_armcount_mark in the driver?)")
    # Segment k runs from mark k to mark k+1; the last mark ('end') closes the run.
    mac_divisor = 32 if "i8mm" in meta["variant"] or "mmla" in meta["variant"] else 16
    layers, order = {}, []
    phases = {"push_frame": zero(), "infer": zero()}
    glue = {"push_frame": zero(), "infer": zero()}
    phase = None
    seg_blocks = []  # (layer key or phase glue key, {block: count})
    for k in range(len(labs) - 1):
        lab, seg = labs[k], diff(marks[k], marks[k + 1])
        if lab["what"] == "push":
            phase = "push_frame"
        elif lab["what"] == "infer":
            phase = "infer"
        if lab["what"] == "end":
            continue  # driver code between frames
        phases[phase] = add(phases[phase], seg)
        if lab["what"] == "op":
            key = (lab["plan"], lab["index"])
            if key not in layers:
                layers[key] = {"plan": lab["plan"], "index": lab["index"], "name": lab["name"], "kind": lab["kind"],
                               "input": lab["input"], "macs": 0, **zero()}
                if lab["conv"] != "-":  # in_h, in_w, cin, cout, kh, kw, stride_h, stride_w, pad_top, pad_left
                    layers[key]["conv"] = dict(zip(["in_h", "in_w", "cin", "cout", "kh", "kw", "stride_h", "stride_w",
                                            "pad_top", "pad_left"], map(int, lab["conv"].split(","))))
                order.append(key)
            row = layers[key]
            row["macs"] += lab["macs"]
            for c in CLASSES:
                row[c] += seg[c]
        else:
            glue[phase] = add(glue[phase], seg)
            key = ("glue", phase)
        if blocks_after:
            seg_blocks.append((key, blocks_after[k + 1]))
    rows = [layers[k] for k in order]
    for row in rows:
        dots = row["sdot"] + row["smmla"]
        row["ideal"] = row["macs"] / mac_divisor if row["macs"] else None
        row["dot_per_ideal"] = dots / row["ideal"] if row["ideal"] else None
        row["insns_per_ideal"] = row["insns"] / row["ideal"] if row["ideal"] else None
        row["dot_share"] = dots / row["insns"] if row["insns"] else 0.0
    kinds = {}  # (plan, kind, input type) -> sums
    for r in rows:
        k = kinds.setdefault((r["plan"], r["kind"], r["input"]), {"plan": r["plan"], "kind": r["kind"], "input": r["input"],
                                                                  "ops": 0, "macs": 0, **zero()})
        k["ops"] += 1
        k["macs"] += r["macs"]
        for c in CLASSES:
            k[c] += r[c]
    frames = int(meta["frames"])
    total = add(phases["push_frame"], phases["infer"])
    result = {
        "package": meta["package"], "model": meta["model"], "target": meta["target"], "variant": meta["variant"],
        "frames": frames, "warmup": int(meta["warmup"]), "clip_frames": int(meta["clip_frames"]),
        "valid_frames": int(meta["valid"]), "ideal_macs_per_dot": mac_divisor,
        "counts_over_frames": "summed over the counted frames" if frames > 1 else "one frame",
        "push_frame": phases["push_frame"], "infer": phases["infer"], "frame": total,
        "glue": {p: glue[p] for p in glue}, "process": end,
        "macs": sum(r["macs"] for r in rows), "layers": rows, "kinds": list(kinds.values()),
        "command": " ".join(shlex.quote(c) for c in cmd),
    }
    if args.mca:
        import mca  # beside this file
        result["estimate"] = mca.estimate(blocks, seg_blocks, rows, work, model)
    return result


def fmt_ratio(x):
    return "-" if x is None else f"{x:.2f}"


def text_report(p):
    out = [f"armcount: package {p['package']} (target {p['target']}, variant {p['variant']}), "
           f"{p['frames']} frame(s) after {p['warmup']} warm-up, T {p['clip_frames']}, valid {p['valid_frames']}; "
           f"ideal = MACs / {p['ideal_macs_per_dot']}"]
    out.append(f"{'plan':5} {'#':>3} {'name':34} {'kind':10} {'in':3} {'MACs':>11} {'insns':>11} {'sdot':>9} {'smmla':>7} "
               f"{'ideal':>10} {'dot/ideal':>9} {'insns/ideal':>11} {'dot%':>5}")
    for r in p["layers"]:
        ideal = "-" if r["ideal"] is None else f"{r['ideal']:.0f}"
        out.append(f"{r['plan']:5} {r['index']:3d} {r['name'][:34]:34} {r['kind']:10} {r['input']:3} {r['macs']:11d} {r['insns']:11d} "
                   f"{r['sdot']:9d} {r['smmla']:7d} {ideal:>10} {fmt_ratio(r['dot_per_ideal']):>9} "
                   f"{fmt_ratio(r['insns_per_ideal']):>11} {100 * r['dot_share']:5.1f}")
    out.append(f"per op kind: {'plan':5} {'kind':10} {'in':3} {'ops':>4} {'MACs':>11} {'insns':>11} {'sdot':>9} "
               f"{'insns/ideal':>11}")
    for k in p["kinds"]:
        ratio = fmt_ratio(k["insns"] / (k["macs"] / p["ideal_macs_per_dot"]) if k["macs"] else None)
        out.append(f"             {k['plan']:5} {k['kind']:10} {k['input']:3} {k['ops']:4d} {k['macs']:11d} "
                   f"{k['insns']:11d} {k['sdot']:9d} {ratio:>11}")
    for ph in ("push_frame", "infer"):
        ops = sum(r["insns"] for r in p["layers"] if (r["plan"] == "frame") == (ph == "push_frame"))
        out.append(f"{ph}: {p[ph]['insns']} instructions ({ops} in ops, {p['glue'][ph]['insns']} runtime glue and "
                   f"marker overhead), sdot {p[ph]['sdot']}, smmla {p[ph]['smmla']}")
    out.append(f"frame (push_frame + infer): {p['frame']['insns']} instructions, sdot {p['frame']['sdot']}, "
               f"smmla {p['frame']['smmla']}, {p['macs']} MACs")
    if "estimate" in p:
        for e in p["estimate"]["cores"]:
            out.append(f"estimate (llvm-mca-14 -mcpu={e['mcpu']}, {e['label']} at {e['ghz']} GHz): "
                       f"{e['frame_ms']:.3f} ms per frame (push_frame {e['push_frame_ms']:.3f} + infer "
                       f"{e['infer_ms']:.3f}); an estimate, not a measurement")
    return "\n".join(out)


def check(p):
    """The ctest's sanity checks: counts exist, NEON convs run sdot, the ops account for the frame."""
    errors = []
    if p["frame"]["insns"] <= 0:
        errors.append("no instructions counted")
    ops = sum(r["insns"] for r in p["layers"])
    glue = p["glue"]["push_frame"]["insns"] + p["glue"]["infer"]["insns"]
    if ops + glue != p["frame"]["insns"]:
        errors.append(f"ops {ops} + glue {glue} != frame {p['frame']['insns']}")
    # Glue: the runtime between ops, the observer hooks and the marker calls; a few % at most.
    if glue > 0.05 * p["frame"]["insns"]:
        errors.append(f"glue {glue} is more than 5% of the frame's {p['frame']['insns']} instructions")
    if p["variant"] != "scalar":
        for r in p["layers"]:
            # int8 convs run dot products; 16x8 (int16 input) ones run widening multiply-adds.
            if r["kind"] == "conv" and r["input"] == "s8" and r["macs"] > 0 and r["sdot"] + r["smmla"] == 0:
                errors.append(f"int8 conv {r['name']} ran no sdot/smmla under variant {p['variant']}")
    if not any(r["kind"] == "conv" for r in p["layers"]):
        errors.append("no conv layer counted")
    return errors


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--driver", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--qemu", default="qemu-aarch64 -cpu max -L /usr/aarch64-linux-gnu")
    ap.add_argument("--model", action="append", help="linked model (repeatable; default edge)")
    ap.add_argument("--frames", type=int, default=1)
    ap.add_argument("--warmup", type=int, default=None, help="default T-1 (the counted infer sees a full ring)")
    ap.add_argument("--json")
    ap.add_argument("--mca", action="store_true", help="add llvm-mca-14 cycle estimates (slower)")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--work", help="directory for the raw counts and labels (default: a temporary one)")
    args = ap.parse_args()
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    models = args.model or ["edge"]
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or tmp
        os.makedirs(work, exist_ok=True)
        packages = [run_package(args, m, work) for m in models]
    print("\n\n".join(text_report(p) for p in packages))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"tool": "armcount", "schema": 1, "deterministic": True, "packages": packages}, f, indent=1)
    if args.check:
        errors = [f"{p['package']}: {e}" for p in packages for e in check(p)]
        for e in errors:
            print("armcount --check:", e, file=sys.stderr)
        if errors:
            sys.exit(1)
        print("armcount --check: ok")


if __name__ == "__main__":
    main()
