"""Joins the measurements of tools/bench/peers.sh into the ratio table (peer CPU time / sqhoi CPU time; > 1:
sqhoi is faster) and writes it as markdown and JSON.

    peers_table.py --dir OUT --command "bash tools/bench/peers.sh"   (reads OUT/{sqhoi,onednn_*,python}.json)
"""
import argparse
import json
import os
import platform
import subprocess


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        return {"error": f"{os.path.basename(path)}: {e}"}


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--command", default="bash tools/bench/peers.sh")
    args = ap.parse_args()
    d = args.dir
    sq = load(os.path.join(d, "sqhoi.json"))
    py = load(os.path.join(d, "python.json"))
    dnnl = {k: load(os.path.join(d, f"onednn_{k}.json")) for k in ("vnni", "unrestricted")}

    if "error" in sq:
        raise SystemExit(f"peers_table: no sqhoi measurement ({sq['error']})")
    frame_convs = [k for k in sq["kinds"] if k["plan"] == "frame" and k["kind"] == "conv"]
    sqhoi = {"convs": (sum(k["ms_p50"] for k in frame_convs), sum(k["cpu_ms_p50"] for k in frame_convs)),
             "backbone": (sq["push_frame_ms"]["p50"], sq["push_frame_cpu_ms"]["p50"]),
             "temporal": (sq["infer_ms"]["p50"], sq["infer_cpu_ms"]["p50"])}
    sq_label = {"convs": f"sqhoi int8 {sq['variant']}: 20 conv ops (sum of per-layer p50)",
                "backbone": f"sqhoi int8 {sq['variant']}: push_frame p50",
                "temporal": f"sqhoi int8 {sq['variant']}: infer p50, valid {sq['valid_frames']}"}

    def entry(workload, peer, res, note=""):
        wall, cpu = sqhoi[workload]
        row = {"workload": workload, "sqhoi": sq_label[workload], "sqhoi_cpu_ms": cpu, "sqhoi_ms": wall, "peer": peer}
        if not isinstance(res, dict) or "cpu_ms_median" not in res:
            row.update(peer_cpu_ms=None, peer_ms=None, ratio=None, wall_ratio=None,
                       note=(res or {}).get("error", "not measured").splitlines()[0][:160])
        else:
            row.update(peer_cpu_ms=res["cpu_ms_median"], peer_ms=res["ms_median"],
                       ratio=res["cpu_ms_median"] / cpu, wall_ratio=res["ms_median"] / wall, note=note)
        return row

    def impl(res):
        return ", ".join(res.get("impl", [])) if isinstance(res, dict) else ""

    rows = [
        entry("convs", "oneDNN 2.6, ONEDNN_MAX_CPU_ISA=AVX512_CORE_VNNI", dnnl["vnni"], impl(dnnl["vnni"])),
        entry("convs", "oneDNN 2.6, unrestricted ISA (AMX if the CPU has it)", dnnl["unrestricted"],
              impl(dnnl["unrestricted"])),
        entry("backbone", "PyTorch int8 (FX, onednn engine)", py.get("torch_int8_onednn_backbone")),
        entry("backbone", "PyTorch int8 (FX, qnnpack engine)", py.get("torch_int8_qnnpack_backbone")),
        entry("backbone", "PyTorch fp32 channels_last", py.get("torch_fp32_channels_last_backbone")),
        entry("backbone", "OpenCV DNN fp32 (ONNX export)", py.get("opencv_fp32_backbone")),
        entry("backbone", "OpenCV DNN int8 (Net.quantize of the ONNX net)", py.get("opencv_int8_backbone")),
        entry("temporal", f"PyTorch fp32 ({py.get('blas', '?')} BLAS)", py.get("torch_fp32_temporal")),
        entry("temporal", "PyTorch dynamic int8 Linears (quantize_dynamic, onednn)",
              py.get("torch_dynamic_int8_temporal")),
    ]
    machine = cpu_model()
    lines = [f"Command: `{args.command}` (single thread; medians of repeated runs after warm-up; CPU ms =",
             "process CPU time per run, immune to other load on a shared machine; wall ratio for reference)", "",
             f"Machine: {machine}, {os.cpu_count()} logical CPUs", "",
             "| workload | sqhoi | sqhoi CPU ms | peer | peer CPU ms | peer / sqhoi | wall ratio | note |",
             "|---|---|---|---|---|---|---|---|"]

    def fmt(v):
        return "—" if v is None else f"{v:.2f}"
    for r in rows:
        lines.append(f"| {r['workload']} | {r['sqhoi']} | {r['sqhoi_cpu_ms']:.2f} | {r['peer']} | {fmt(r['peer_cpu_ms'])} | "
                     f"{fmt(r['ratio'])} | {fmt(r['wall_ratio'])} | {r['note']} |")
    md = "\n".join(lines) + "\n"
    with open(os.path.join(d, "peers.md"), "w") as f:
        f.write(md)
    with open(os.path.join(d, "peers.json"), "w") as f:
        json.dump({"command": args.command, "machine": machine, "rows": rows,
                   "sqhoi": {"model": sq["model"], "variant": sq["variant"], "threads": sq["threads"]}}, f, indent=2)
        f.write("\n")
    print(md)


if __name__ == "__main__":
    main()
