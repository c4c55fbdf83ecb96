"""Fake-quant simulation of the backbone, to compare lowering options before building them.

Not bit-exact with the int8 runtime: it quantizes like codegen (BN folded, int8 symmetric per
output channel weights, per-tensor min/max activations over the calibration clips, the residual
block's conv output and block output each quantized) but rounds in float. The temporal modules
run in float on the simulated features, so the printed top-1 agreement with the float model is
the backbone's share of the int8 disagreements (docs/parity.md, "What limits the agreement").

  /usr/bin/python3 models/sqhoi/backbone_quant_sim.py --checkpoint models/trained/edge \
      --dataset build/release/synth_edge --calibration build/release/models/edge_trained_calibration_1/clips
"""
import argparse
import json
import os
import sys

import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sqhoi import safetensors_io  # noqa: E402
from sqhoi.config import load_config  # noqa: E402
from sqhoi.export import load_state  # noqa: E402
from sqhoi.model import SQHOI  # noqa: E402


def fold(conv, bn):
    s = bn.weight / torch.sqrt(bn.running_var + bn.eps)
    return (conv.weight * s[:, None, None, None]).detach(), (bn.bias - bn.running_mean * s).detach()


def folded_convs(bb):
    """name -> (weight, bias, stride, padding) with BatchNorm folded, codegen's tensor names."""
    convs = {"conv1": (*fold(bb.conv1, bb.bn1), 2, 3)}
    for i in range(1, 5):
        for j, blk in enumerate(getattr(bb, f"layer{i}")):
            n = f"layer{i}.{j}"
            convs[n + ".conv1"] = (*fold(blk.conv1, blk.bn1), blk.conv1.stride[0], 1)
            convs[n + ".conv2"] = (*fold(blk.conv2, blk.bn2), 1, 1)
            if blk.downsample is not None:
                convs[n + ".downsample"] = (*fold(blk.downsample[0], blk.downsample[1]), blk.downsample[0].stride[0], 0)
    return convs


def int8_weights(w):
    s = w.abs().amax((1, 2, 3), keepdim=True).clamp_min(1e-12) / 127
    return torch.round(w / s) * s


class Quantizer:
    """First pass records each tensor's range; then bits(name) -> 8 (asymmetric), 16 (symmetric) or None."""

    def __init__(self, bits):
        self.bits, self.ranges, self.calibrating = bits, {}, True

    def __call__(self, name, x):
        if self.calibrating:
            lo, hi = self.ranges.get(name, (0.0, 0.0))
            self.ranges[name] = (min(lo, x.min().item()), max(hi, x.max().item()))
            return x
        b = self.bits(name)
        if b is None:
            return x
        lo, hi = self.ranges[name]
        if b == 8:
            s = max(hi - lo, 1e-12) / 255
            zp = round(-128 - lo / s)
            return (torch.clamp(torch.round(x / s) + zp, -128, 127) - zp) * s
        s = max(abs(lo), abs(hi), 1e-12) / 32767
        return torch.clamp(torch.round(x / s), -32767, 32767) * s


def backbone(x, convs, q, quantize_weights):
    def conv(n, x):
        w, b, stride, pad = convs[n]
        return F.conv2d(x, int8_weights(w) if quantize_weights else w, b, stride, pad)

    x = q("conv1", torch.relu(conv("conv1", x)))
    x = q("maxpool", F.max_pool2d(x, 3, 2, 1))
    for i in range(1, 5):
        for j in range(2):
            n = f"layer{i}.{j}"
            identity = q(n + ".downsample", conv(n + ".downsample", x)) if n + ".downsample" in convs else x
            y = q(n + ".conv1", torch.relu(conv(n + ".conv1", x)))
            y = q(n + ".conv2", conv(n + ".conv2", y))
            x = q(n, torch.relu(y + identity))
    return q("features", x.mean((2, 3)))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="directory with model.safetensors and config.json")
    p.add_argument("--dataset", required=True, help="sqhoi-synth dataset directory")
    p.add_argument("--split", default="S0")
    p.add_argument("--calibration", required=True, help="directory of sqhoi-synth calibration clips")
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    cfg = load_config(os.path.join(a.checkpoint, "config.json"))
    model = SQHOI(cfg)
    load_state(model, os.path.join(a.checkpoint, "model.safetensors"))
    model.eval()

    def load(path):
        return torch.tensor(safetensors_io.read(path)["input.clip"])

    test = json.load(open(os.path.join(a.dataset, "splits", f"{a.split}.json")))["test"]
    print(f"loading {len(test)} test clips", file=sys.stderr, flush=True)
    clips = torch.stack([load(os.path.join(a.dataset, t)) for t in test])
    cal = torch.stack([load(os.path.join(a.calibration, f)) for f in sorted(os.listdir(a.calibration))])
    convs = folded_convs(model.backbone)
    T = cfg["frames"]
    valid = torch.full((len(clips),), T)

    def features(c, q, quantize_weights=True):
        out = []
        with torch.no_grad():
            for i in range(0, len(c), 8):
                x = model.normalise(c[i:i + 8]).flatten(0, 1)
                out.append(backbone(x, convs, q, quantize_weights).view(x.shape[0] // T, T, -1))
        return torch.cat(out)

    f_ref = features(clips, lambda n, x: x, quantize_weights=False)
    with torch.no_grad():
        ref = model.temporal(f_ref, valid)
    heads = ("action", "verb", "noun")
    ref_top = {h: ref[f"{h}_logits"].argmax(-1) for h in heads}

    def run(label, bits, range_scale=1.0):
        q = Quantizer(bits)
        features(cal, q)
        q.calibrating = False
        q.ranges = {n: (lo * range_scale, hi * range_scale) for n, (lo, hi) in q.ranges.items()}
        f = features(clips, q)
        sqnr = 10 * torch.log10((f_ref ** 2).sum() / ((f_ref - f) ** 2).sum()).item()
        with torch.no_grad():
            out = model.temporal(f, valid)
        agree = "/".join(str(int((out[f"{h}_logits"].argmax(-1) == ref_top[h]).sum())) for h in heads)
        print(f"{label:52s} features {sqnr:5.1f} dB, agreement action/verb/noun {agree} of {len(clips)}", flush=True)

    for h in heads:
        top2 = ref[f"{h}_logits"].topk(2, -1).values
        margins = (top2[:, 0] - top2[:, 1]).sort().values
        print(f"{h} float top-1 margins, smallest five: {[round(v, 3) for v in margins[:5].tolist()]} "
              f"(logit std {ref[f'{h}_logits'].std().item():.2f})")
    run("int8 weights, float activations", lambda n: None)
    run("int8 weights and activations (the package)", lambda n: 8)
    run("int8, block outputs and features int16", lambda n: 16 if n.count(".") == 1 or n == "features" else 8)
    run("int8 weights, int16 activations (range x1.5)", lambda n: 16, range_scale=1.5)


if __name__ == "__main__":
    main()
