#!/usr/bin/env python3
"""The ARM peer table of tools/bench/arm_peers.sh.

  arm_peers_table.py shapes --edge-json EDGE.json --out DIR   writes DIR/{resnet18,edge}.shapes
  arm_peers_table.py table --out DIR [--command CMD]          reads DIR/<set>.<impl>.{counts,labels},
                                                              writes DIR/arm_peers.{md,json}
Ratios are peer / sqhoi instructions: above 1.0 sqhoi needs fewer.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "armcount"))
import armcount  # noqa: E402  (read_counts)

# The 20 convs of ResNet-18 at 256x256 (sqhoi-kernels-bench's kShapes, peers.sh's oneDNN peer):
# name, in_hw, cin, cout, k, stride, pad, count.
RESNET18 = [
    ("conv1_7x7s2", 256, 3, 64, 7, 2, 3, 1), ("layer1_3x3", 64, 64, 64, 3, 1, 1, 4),
    ("layer2_3x3s2", 64, 64, 128, 3, 2, 1, 1), ("layer2_3x3", 32, 128, 128, 3, 1, 1, 3),
    ("layer2_1x1s2", 64, 64, 128, 1, 2, 0, 1), ("layer3_3x3s2", 32, 128, 256, 3, 2, 1, 1),
    ("layer3_3x3", 16, 256, 256, 3, 1, 1, 3), ("layer3_1x1s2", 32, 128, 256, 1, 2, 0, 1),
    ("layer4_3x3s2", 16, 256, 512, 3, 2, 1, 1), ("layer4_3x3", 8, 512, 512, 3, 1, 1, 3),
    ("layer4_1x1s2", 16, 256, 512, 1, 2, 0, 1),
]


def write_shapes(args):
    rows = {"resnet18": [(n, hw, hw, ci, co, k, k, s, p, p, c) for n, hw, ci, co, k, s, p, c in RESNET18], "edge": []}
    edge = json.load(open(args.edge_json))["packages"][0]
    for r in edge["layers"]:
        g = r.get("conv")
        if r["plan"] != "frame" or g is None or r["input"] != "s8":
            continue
        if g["stride_h"] != g["stride_w"]:
            raise SystemExit(f"arm_peers_table: {r['name']} has unequal strides")
        rows["edge"].append((r["name"], g["in_h"], g["in_w"], g["cin"], g["cout"], g["kh"], g["kw"], g["stride_h"],
                             g["pad_top"], g["pad_left"], 1))
    for name, shapes in rows.items():
        with open(os.path.join(args.out, f"{name}.shapes"), "w") as f:
            for s in shapes:
                f.write(" ".join(map(str, s)) + "\n")


def per_conv(out, set_name, impl):
    marks, _, _, _ = armcount.read_counts(os.path.join(out, f"{set_name}.{impl}.counts"))
    labels = [l.rstrip("\n").split("\t") for l in open(os.path.join(out, f"{set_name}.{impl}.labels"))]
    labels = [l[1] for l in labels if l[0] == "mark"]
    if len(labels) != len(marks):
        raise SystemExit(f"arm_peers_table: {set_name}.{impl}: {len(marks)} marks, {len(labels)} labels")
    convs, order = {}, []
    for k in range(len(labels) - 1):
        if labels[k] == "-":
            continue
        seg = armcount.diff(marks[k], marks[k + 1])
        if labels[k] not in convs:
            convs[labels[k]] = armcount.zero()
            order.append(labels[k])
        convs[labels[k]] = armcount.add(convs[labels[k]], seg)
    return convs, order


def macs_of(line):
    n, ih, iw, ci, co, kh, kw, s, pt, pl, c = line.split()
    ih, iw, ci, co, kh, kw, s, pt, pl, c = map(int, (ih, iw, ci, co, kh, kw, s, pt, pl, c))
    oh, ow = (ih + 2 * pt - kh) // s + 1, (iw + 2 * pl - kw) // s + 1
    return n, oh * ow * co * kh * kw * ci * c, kh, c


def table(args):
    result = {"tool": "arm_peers", "command": args.command, "sets": {}}
    md = [f"Command: `{args.command}` (exact instruction counts under qemu-aarch64 -cpu max with the armcount "
          "plugin; deterministic). Ratio = XNNPACK / sqhoi instructions (> 1: sqhoi needs fewer).", ""]
    for set_name in ("resnet18", "edge"):
        x, order = per_conv(args.out, set_name, "xnnpack")
        q, _ = per_conv(args.out, set_name, "sqhoi")
        info = {}
        for line in open(os.path.join(args.out, f"{set_name}.shapes")):
            n, macs, k, count = macs_of(line)
            info[n] = (macs, k, count)
        rows = []
        for n in order:
            macs, k, count = info[n]
            rows.append({"conv": n, "count": count, "macs": macs, "xnnpack_insns": x[n]["insns"],
                         "sqhoi_insns": q[n]["insns"], "sqhoi_sdot": q[n]["sdot"], "xnnpack_sdot": x[n]["sdot"],
                         "ratio": x[n]["insns"] / q[n]["insns"] if q[n]["insns"] else None,
                         "sqhoi_sdot_share": q[n]["sdot"] / q[n]["insns"] if q[n]["insns"] else 0.0,
                         "xnnpack_sdot_share": x[n]["sdot"] / x[n]["insns"] if x[n]["insns"] else 0.0, "k": k})
        tx, tq = sum(r["xnnpack_insns"] for r in rows), sum(r["sqhoi_insns"] for r in rows)
        total = {"xnnpack_insns": tx, "sqhoi_insns": tq, "ratio": tx / tq if tq else None,
                 "macs": sum(r["macs"] for r in rows),
                 "sqhoi_sdot": sum(r["sqhoi_sdot"] for r in rows), "xnnpack_sdot": sum(r["xnnpack_sdot"] for r in rows)}
        three = [r for r in rows if r["k"] == 3]
        if three:
            total["sqhoi_3x3_sdot_share"] = sum(r["sqhoi_sdot"] for r in three) / sum(r["sqhoi_insns"] for r in three)
            total["xnnpack_3x3_sdot_share"] = (sum(r["xnnpack_sdot"] for r in three) /
                                               sum(r["xnnpack_insns"] for r in three))
        result["sets"][set_name] = {"convs": rows, "total": total}
        title = "20 ResNet-18 int8 convs at 256x256" if set_name == "resnet18" else "edge backbone convs (int8)"
        md += [f"**{title}**", "",
               "| conv (runs) | MMAC | XNNPACK insns | sqhoi insns | ratio | XNNPACK sdot % | sqhoi sdot % |",
               "|---|---|---|---|---|---|---|"]
        for r in rows:
            md.append(f"| {r['conv']} ({r['count']}) | {r['macs'] / 1e6:.1f} | {r['xnnpack_insns']:,} | "
                      f"{r['sqhoi_insns']:,} | {r['ratio']:.2f} | {100 * r['xnnpack_sdot_share']:.1f} | "
                      f"{100 * r['sqhoi_sdot_share']:.1f} |")
        md.append(f"| **total** | **{total['macs'] / 1e6:.1f}** | **{tx:,}** | **{tq:,}** | **{total['ratio']:.2f}** | "
                  f"{100 * total['xnnpack_sdot'] / tx:.1f} | {100 * total['sqhoi_sdot'] / tq:.1f} |")
        if three:
            md.append(f"\n3x3 convs: sdot is {100 * total['sqhoi_3x3_sdot_share']:.1f}% of sqhoi's instructions, "
                      f"{100 * total['xnnpack_3x3_sdot_share']:.1f}% of XNNPACK's.")
        md.append("")
    text = "\n".join(md)
    print(text)
    with open(os.path.join(args.out, "arm_peers.md"), "w") as f:
        f.write(text + "\n")
    with open(os.path.join(args.out, "arm_peers.json"), "w") as f:
        json.dump(result, f, indent=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("shapes")
    s.add_argument("--edge-json", required=True)
    s.add_argument("--out", required=True)
    t = sub.add_parser("table")
    t.add_argument("--out", required=True)
    t.add_argument("--command", default="bash tools/bench/arm_peers.sh")
    args = ap.parse_args()
    write_shapes(args) if args.cmd == "shapes" else table(args)


if __name__ == "__main__":
    main()
