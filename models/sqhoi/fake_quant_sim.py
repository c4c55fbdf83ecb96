"""Fake-quant simulation of the whole network, to compare lowerings before building them.

Not bit-exact with the int8 runtime: it quantizes like codegen (BN folded; int8 symmetric per
output channel weights; per-tensor min/max activations over the calibration clips, int8
asymmetric or int16 symmetric; each encoder's token row its own tensor, as
`--split-token-rows`) but rounds in float, and keeps the attention scores and probabilities in
float (int16 in the package). Its "package" lowering reproduces the package's logit SQNR
(35.7 / 28.6 / 28.7 dB against 35 / 28.5 / 28 measured by sqhoi-parity), so its rows say what
another precision would buy (docs/parity.md, "What limits the agreement"). Each row prints the
backbone features' and the logits' SQNR, the theta error and the top-1 agreement with float.

  /usr/bin/python3 models/sqhoi/fake_quant_sim.py --checkpoint models/trained/edge \
      --dataset build/release/synth_edge --calibration build/release/models/sqhoi_calibration_7_1/clips
"""
import argparse
import json
import math
import os
import sys

import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from sqhoi import safetensors_io  # noqa: E402
from sqhoi.config import load_config  # noqa: E402
from sqhoi.export import load_state  # noqa: E402
from sqhoi.model import HAND_PARAMS, SQHOI  # noqa: E402
from sqhoi.superquadric import decode_theta  # noqa: E402
from sqhoi.transformer import sine_pe  # noqa: E402

HEADS = ("action", "verb", "noun")
# The package's --int16-linears (models/CMakeLists.txt): the heads, and the geometric decoder's branch outputs.
INT16_LINEARS = ("hand_mlp.fc3", "theta_raw") + tuple(
    f"geo_decoder.layers.{i}.{n}" for i in range(2) for n in ("self_attn.out_proj", "cross_attn.out_proj", "ffn.fc2"))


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


def int8_codes(w):
    """Symmetric per output channel (dimension 0): (codes in [-127, 127], scales)."""
    s = w.abs().amax(tuple(range(1, w.dim())), keepdim=True).clamp_min(1e-12) / 127
    return torch.round(w / s), s


def int8_weights(w):
    codes, s = int8_codes(w)
    return codes * s


class Quantizer:
    """First pass records each tensor's range; then bits(name) -> 8 (asymmetric), 16 (symmetric, range
    times int16_range_scale) or None (float)."""

    def __init__(self, bits, int16_range_scale=1.0):
        self.bits, self.scale16, self.ranges, self.calibrating = bits, int16_range_scale, {}, True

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
        s = max(abs(lo), abs(hi), 1e-12) * self.scale16 / 32767
        return torch.clamp(torch.round(x / s), -32767, 32767) * s


FLOAT = Quantizer(lambda n: None)
FLOAT.calibrating = False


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


def divide(x, s):
    return x if s is None else x / s


class Temporal:
    """model.temporal() with every tensor codegen lowers passed through q(name, x). Residual streams
    are named "stream:<module>..."; split token rows "<name>.token" / "<name>.rows". smooth: LayerNorm
    name -> per-channel s (SmoothQuant: the LayerNorm output, and the PE added to it, divided by s, the
    reading Linears' weight columns multiplied by s; the same float math)."""

    def __init__(self, model, q, quantize_weights, smooth=None):
        self.m, self.q, self.qw, self.smooth = model, q, quantize_weights, smooth or {}

    def linear(self, name, mod, x, s=None):
        w = mod.weight if s is None else mod.weight * s
        return self.q(name, F.linear(x, int8_weights(w) if self.qw else w, mod.bias))

    def rows(self, name, y, split):
        if not split:
            return self.q(name, y)
        return torch.cat([self.q(name + ".token", y[:, :1]), self.q(name + ".rows", y[:, 1:])], 1)

    def attention(self, name, a, qin, kin, vin, allowed, s_q=None, s_kv=None):
        B, Lq, d = qin.shape
        h, dh = a.heads, d // a.heads
        Q = self.linear(name + ".q_proj", a.q_proj, qin, s_q).view(B, Lq, h, dh).transpose(1, 2)
        K = self.linear(name + ".k_proj", a.k_proj, kin, s_kv).view(B, -1, h, dh).transpose(1, 2)
        V = self.linear(name + ".v_proj", a.v_proj, vin, s_kv).view(B, -1, h, dh).transpose(1, 2)
        scores = (Q @ K.transpose(-1, -2)) / math.sqrt(dh)
        if allowed is not None:
            any_key = allowed.any(-1, keepdim=True)
            scores = scores.masked_fill(~(allowed | ~any_key)[:, None], float("-inf"))
            probs = scores.softmax(-1) * any_key[:, None].to(scores.dtype)
        else:
            probs = scores.softmax(-1)
        out = self.q(name + ".attention", (probs @ V).transpose(1, 2).reshape(B, Lq, d))
        return self.linear(name + ".out_proj", a.out_proj, out)

    def ffn(self, name, f, x, s=None):
        return self.linear(name + ".fc2", f.fc2, torch.relu(self.linear(name + ".fc1", f.fc1, x, s)))

    def encoder(self, name, enc, x, key_present):
        B, L, d = x.shape
        x = self.rows("stream:" + name + ".input", torch.cat([enc.token.expand(B, 1, d), x], 1), True)
        pe = sine_pe(L + 1, d).to(x)
        keys = torch.cat([torch.ones_like(key_present[:, :1]), key_present], 1)
        allowed = keys[:, None, :].expand(B, L + 1, L + 1)
        for i, layer in enumerate(enc.layers):
            n = f"{name}.layers.{i}"
            s1, s2 = self.smooth.get(n + ".norm1"), self.smooth.get(n + ".norm2")
            h = self.rows(n + ".norm1", divide(layer.norm1(x), s1), True)
            hp = self.q(n + ".norm1_pe", h + divide(pe, s1))
            x = self.rows("stream:" + n + ".residual1",
                          x + self.attention(n + ".self_attn", layer.self_attn, hp, hp, h, allowed, s1, s1), True)
            h = self.rows(n + ".norm2", divide(layer.norm2(x), s2), True)
            x = self.rows("stream:" + n + ".out", x + self.ffn(n + ".ffn", layer.ffn, h, s2), True)
        return self.rows(name + ".out", enc.norm(x), True)

    def decoder(self, name, dec, q, mem, cross_allowed):
        d = q.shape[-1]
        pe_q = sine_pe(q.shape[1], d).to(q)
        mem_pe = self.q(name + ".memory_pe", mem + sine_pe(mem.shape[1], d, start=1).to(q))
        for i, layer in enumerate(dec.layers):
            n = f"{name}.layers.{i}"
            s1, s2, s3 = (self.smooth.get(f"{n}.norm{k}") for k in (1, 2, 3))
            h = self.q(n + ".norm1", divide(layer.norm1(q), s1))
            hp = self.q(n + ".norm1_pe", h + divide(pe_q, s1))
            q = self.q("stream:" + n + ".residual1",
                       q + self.attention(n + ".self_attn", layer.self_attn, hp, hp, h, None, s1, s1))
            hp = self.q(n + ".norm2_pe", self.q(n + ".norm2", divide(layer.norm2(q), s2)) + divide(pe_q, s2))
            q = self.q("stream:" + n + ".residual2",
                       q + self.attention(n + ".cross_attn", layer.cross_attn, hp, mem_pe, mem, cross_allowed, s2))
            h = self.q(n + ".norm3", divide(layer.norm3(q), s3))
            q = self.q("stream:" + n + ".out", q + self.ffn(n + ".ffn", layer.ffn, h, s3))
        return self.q(name + ".out", dec.norm(q))

    def mlp(self, name, mlp, x, out_name):
        """fc1 -> ReLU -> fc2 -> ReLU -> fc3; fc3's output is the plan tensor out_name."""
        x = torch.relu(self.linear(name + ".fc1", mlp.fc1, x))
        return self.linear(out_name, mlp.fc3, torch.relu(self.linear(name + ".fc2", mlp.fc2, x)))

    def __call__(self, features, valid):
        m = self.m
        B, T, _ = features.shape
        x = self.q("features", features)
        if m.feat_proj is not None:
            x = self.linear("feat_proj", m.feat_proj, x)
        frame = torch.arange(T)
        present = frame[None, :] < valid[:, None]
        app = self.encoder("app_encoder", m.app_encoder, x, present)
        t_img, x_app = app[:, 0], app[:, 1:]
        window = (frame // m.t)[None, :] == torch.arange(m.N)[:, None]
        t_geo = self.decoder("geo_decoder", m.geo_decoder, m.geo_decoder.query.expand(B, -1, -1), x,
                             window[None] & present[:, None, :])
        theta_raw = self.linear("theta_raw", m.sq_head, t_geo.flatten(1))
        theta = self.q("theta", decode_theta(theta_raw))
        hand = self.encoder("hand_encoder", m.hand_encoder, t_geo, torch.ones(B, m.N, dtype=torch.bool))
        t_verb, x_geo = hand[:, 0], hand[:, 1:]
        params = self.mlp("hand_mlp", m.hand_mlp, x_geo, "hand_mlp.fc3").reshape(B, T, 2, HAND_PARAMS)
        inter = self.decoder("inter_decoder", m.inter_decoder, x_geo, x_app, present[:, None, :].expand(B, m.N, T))
        action = self.mlp("action_mlp", m.action_mlp, self.q("inter_mean", inter.mean(1)), "action_logits")
        return {"theta_raw": theta_raw, "theta": theta, "hand_params": params,
                "noun_logits": self.linear("noun_logits", m.noun_head, torch.cat([theta, t_img], -1)),
                "verb_logits": self.linear("verb_logits", m.verb_head, torch.cat([t_verb, t_img], -1)),
                "action_logits": action}


def smoothing_scales(model, features, valid, alpha=0.5):
    """SmoothQuant scales of every transformer-layer LayerNorm whose output Linears read:
    s_j = max|x_j|^alpha / max|W_:j|^(1 - alpha) over the calibration clips and the reading weights."""
    x_max = {}

    def record(name, x):
        for suffix in (".token", ".rows"):  # a split token stream: one LayerNorm, one s
            name = name[: -len(suffix)] if name.endswith(suffix) else name
        if name.rsplit(".", 1)[-1] in ("norm1", "norm2", "norm3"):
            m = x.abs().flatten(0, -2).amax(0)
            x_max[name] = torch.maximum(x_max[name], m) if name in x_max else m
        return x

    with torch.no_grad():
        Temporal(model, record, False)(features, valid)
    scales = {}
    for name, xm in x_max.items():
        layer = model.get_submodule(name.rsplit(".", 1)[0])
        norm = name.rsplit(".", 1)[1]
        readers = {"norm1": [layer.self_attn.q_proj, layer.self_attn.k_proj, layer.self_attn.v_proj],
                   "norm2": [layer.cross_attn.q_proj] if hasattr(layer, "cross_attn") else [layer.ffn.fc1],
                   "norm3": [layer.ffn.fc1]}[norm]
        w_max = torch.stack([r.weight.detach().abs().amax(0) for r in readers]).amax(0)
        scales[name] = (xm.clamp_min(1e-5) ** alpha / w_max.clamp_min(1e-5) ** (1 - alpha)).clamp_min(1e-5)
    return scales


def int16_accumulator_bounds(model):
    """(max over output channels of sum_k |w_q|, name, K) of every conv and Linear, largest first: with
    int16 symmetric inputs (|x_q| <= 32767) an int32 accumulator cannot overflow where this stays below
    2^31 / 32767 = 65537 (bias aside)."""
    def worst(w):
        return int8_codes(w)[0].abs().flatten(1).sum(1).max().item()

    rows = [(worst(w), "backbone." + n, w[0].numel()) for n, (w, _, _, _) in folded_convs(model.backbone).items()]
    rows += [(worst(mod.weight.detach()), n, mod.weight.shape[1])
             for n, mod in model.named_modules() if isinstance(mod, torch.nn.Linear) and not n.startswith("backbone")]
    return sorted(rows, reverse=True)


def package_bits(name):
    """The committed package: int16 residual streams and the int16 Linears of INT16_LINEARS, else int8."""
    return 16 if name.startswith("stream:") or name in INT16_LINEARS else 8


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="directory with model.safetensors and config.json")
    p.add_argument("--dataset", required=True, help="sqhoi-synth dataset directory")
    p.add_argument("--split", default="S0")
    p.add_argument("--calibration", required=True, help="directory of sqhoi-synth calibration clips")
    p.add_argument("--threads", type=int, default=2)
    a = p.parse_args()
    split_file = os.path.join(a.dataset, "splits", f"{a.split}.json")
    for path in (os.path.join(a.checkpoint, "config.json"), os.path.join(a.checkpoint, "model.safetensors"), split_file):
        if not os.path.isfile(path):
            raise SystemExit(f"fake_quant_sim: {path} does not exist")
    if not os.path.isdir(a.calibration) or not os.listdir(a.calibration):
        raise SystemExit(f"fake_quant_sim: calibration directory {a.calibration} is missing or empty")
    torch.set_num_threads(a.threads)
    cfg = load_config(os.path.join(a.checkpoint, "config.json"))
    model = SQHOI(cfg)
    load_state(model, os.path.join(a.checkpoint, "model.safetensors"))
    model.eval()

    def load(path):
        return torch.tensor(safetensors_io.read(path)["input.clip"])

    with open(split_file) as f:
        test = json.load(f)["test"]
    print(f"loading {len(test)} test clips", file=sys.stderr, flush=True)
    clips = torch.stack([load(os.path.join(a.dataset, t)) for t in test])
    cal = torch.stack([load(os.path.join(a.calibration, f)) for f in sorted(os.listdir(a.calibration))])
    convs = folded_convs(model.backbone)
    T = cfg["frames"]

    @torch.no_grad()
    def features(c, q, quantize_weights):
        out = []
        for i in range(0, len(c), 8):
            x = model.normalise(c[i:i + 8]).flatten(0, 1)
            out.append(backbone(x, convs, q, quantize_weights).view(x.shape[0] // T, T, -1))
        return torch.cat(out)

    def valid(c):
        return torch.full((len(c),), T)

    bounds = int16_accumulator_bounds(model)
    print(f"16x8 int32 accumulators: {sum(b > 65537 for b, _, _ in bounds)} of {len(bounds)} layers could overflow; "
          "largest sum|w_q| per output channel (limit 65537): "
          + ", ".join(f"{n} {b:.0f} (K {k})" for b, n, k in bounds[:3]))
    f_ref, f_cal = features(clips, FLOAT, False), features(cal, FLOAT, False)
    smooth = smoothing_scales(model, f_cal, valid(cal))
    with torch.no_grad():
        ref = model.temporal(f_ref, valid(clips))
        same = Temporal(model, FLOAT, False)(f_ref, valid(clips))
    for k in ("action_logits", "theta", "hand_params"):  # the traced forward is the model's
        if not torch.allclose(ref[k], same[k], atol=1e-3):
            raise SystemExit(f"fake_quant_sim: Temporal differs from SQHOI.temporal on {k}")
    ref_top = {h: ref[f"{h}_logits"].argmax(-1) for h in HEADS}
    for h in HEADS:
        top2 = ref[f"{h}_logits"].topk(2, -1).values
        margins = (top2[:, 0] - top2[:, 1]).sort().values
        print(f"{h} float top-1 margins, smallest five: {[round(v, 3) for v in margins[:5].tolist()]} "
              f"(logit std {ref[f'{h}_logits'].std().item():.2f})")

    def sqnr(ref_x, x):
        return 10 * torch.log10((ref_x ** 2).sum() / ((ref_x - x) ** 2).sum().clamp_min(1e-30)).item()

    def run(label, backbone_bits, temporal_bits, weights=True, int16_range_scale=1.0, smooth=None):
        """backbone_bits / temporal_bits: name -> 8, 16, None; None for the whole function: float module.
        16x8 rows widen the int16 ranges 1.5x: at the calibrated range saturation dominates (31.3 dB
        backbone features, against 41.9 at 1.5x)."""
        f = f_ref
        if backbone_bits is not None:
            q = Quantizer(backbone_bits, int16_range_scale)
            features(cal, q, weights)
            q.calibrating = False
            f = features(clips, q, weights)
        with torch.no_grad():
            if temporal_bits is None:
                out = model.temporal(f, valid(clips))
            else:
                q = Quantizer(temporal_bits, int16_range_scale)
                Temporal(model, q, weights, smooth)(f_cal, valid(cal))
                q.calibrating = False
                out = Temporal(model, q, weights, smooth)(f, valid(clips))
        agree = "/".join(str(int((out[f"{h}_logits"].argmax(-1) == ref_top[h]).sum())) for h in HEADS)
        logits = "/".join(f"{sqnr(ref[f'{h}_logits'], out[f'{h}_logits']):.1f}" for h in HEADS)
        theta = (ref["theta"] - out["theta"]).abs().mean().item()
        print(f"{label:58s} features {sqnr(f_ref, f):5.1f} dB, logits {logits} dB, theta L1 {theta:.4f}, "
              f"agreement {agree} of {len(clips)}", flush=True)

    def int8(name):
        return 8

    def int16(name):
        return 16

    def weights_only(name):
        return None

    def geo_decoder_16x8(name):
        return 16 if name.startswith(("geo_decoder", "stream:geo_decoder")) else package_bits(name)

    print("backbone only (float temporal modules):")
    run("  int8 weights, float activations", weights_only, None)
    run("  int8 weights and activations (the package)", int8, None)
    run("  int8, block outputs and features int16", lambda n: 16 if n.count(".") == 1 or n == "features" else 8, None)
    run("  int8 weights, int16 activations (16x8)", int16, None, int16_range_scale=1.5)
    print("temporal modules only (float features):")
    run("  int8 weights, float activations", None, weights_only)
    run("  the package", None, package_bits)
    run("  16x8 (int16 activations)", None, int16, int16_range_scale=1.5)
    run("  the package, SmoothQuant (alpha 0.5) on the LayerNorms", None, package_bits, smooth=smooth)
    print("whole network:")
    run("  int8 weights, float activations", weights_only, weights_only)
    run("  the package", int8, package_bits)
    run("  the package, SmoothQuant (alpha 0.5) on the LayerNorms", int8, package_bits, smooth=smooth)
    run("  the package, geo decoder 16x8", int8, geo_decoder_16x8, int16_range_scale=1.5)
    run("  int8 backbone, 16x8 temporal modules", int8, int16, int16_range_scale=1.5)
    run("  16x8 but the stem (conv1, maxpool), 16x8 temporal", lambda n: 8 if n in ("conv1", "maxpool") else 16, int16, int16_range_scale=1.5)
    run("  16x8 everywhere", int16, int16, int16_range_scale=1.5)


if __name__ == "__main__":
    main()
