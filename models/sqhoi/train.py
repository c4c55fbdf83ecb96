#!/usr/bin/python3
"""Trains SQ-HOI on a sqhoi-synth dataset split (docs/synthetic.md, "Training").

  /usr/bin/python3 models/sqhoi/train.py --config models/configs/edge.json --data DIR --split S0 --out DIR

Loss (paper): L1(theta) + L_hand + CE(noun) + CE(verb) + CE(action), L_hand = L1(joints, mm/100) + L1(hand params,
translation x10). Adam, linear warm-up then cosine decay. BatchNorm frozen (MODEL.md): its running statistics are
recalibrated on training frames at the start of every epoch (there are no pretrained statistics to freeze).
Writes OUT/model.safetensors + config.json through the exporter and OUT/metrics.json (test top-1, MEPE).

Resumable runs (--state DIR): DIR/state.pt holds model, optimizer, step, schedule, the epoch's data order and every
RNG state; it is written every --state-minutes and when the --max-minutes budget ends (exit status 3, "paused").
--resume continues from it and gives the same weights, bit for bit, as one uninterrupted run.
"""
import argparse
import json
import math
import os
import sys
import time

if __package__ in (None, ""):  # run as a script: make `import sqhoi` work
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402

from sqhoi import safetensors_io  # noqa: E402
from sqhoi.config import load_config  # noqa: E402
from sqhoi.export import write_checkpoint  # noqa: E402
from sqhoi.init import calibrate_batchnorm, random_init  # noqa: E402
from sqhoi.model import SQHOI  # noqa: E402

LABELS = ("label.verb", "label.noun", "label.action", "label.theta", "label.hand_params", "label.joints")


def load_clip(path, cfg):
    t = safetensors_io.read(path)
    T, S = cfg["frames"], cfg["image_size"]
    if tuple(t["input.clip"].shape) != (T, S, S, 3):
        raise SystemExit(f"train: {path}: input.clip is {list(t['input.clip'].shape)}, config needs {[T, S, S, 3]}")
    for k in LABELS:
        if k not in t:
            raise SystemExit(f"train: {path}: missing tensor '{k}'")
    return t


class ClipSet:
    """All clips of a list in memory, stacked (the edge clips are 442 KB each)."""

    def __init__(self, root, files, cfg):
        clips = [load_clip(os.path.join(root, f), cfg) for f in files]
        self.clip = torch.from_numpy(np.stack([c["input.clip"] for c in clips]))
        self.verb = torch.tensor([int(c["label.verb"][0]) for c in clips])
        self.noun = torch.tensor([int(c["label.noun"][0]) for c in clips])
        self.action = torch.tensor([int(c["label.action"][0]) for c in clips])
        self.theta = torch.from_numpy(np.stack([c["label.theta"] for c in clips]).astype(np.float32))
        self.params = torch.from_numpy(np.stack([c["label.hand_params"] for c in clips]).astype(np.float32))
        self.joints = torch.from_numpy(np.stack([c["label.joints"] for c in clips]).astype(np.float32))

    def __len__(self):
        return len(self.verb)

    def batch(self, idx):
        idx = torch.as_tensor(idx)
        return {k: getattr(self, k)[idx] for k in ("clip", "verb", "noun", "action", "theta", "params", "joints")}


PARAM_SCALE = None


def param_scale():
    """L1 weights per hand parameter: axis-angle and shape 1, translation x10 (metres -> decimetres)."""
    global PARAM_SCALE
    if PARAM_SCALE is None:
        PARAM_SCALE = torch.ones(61)
        PARAM_SCALE[58:61] = 10.0
    return PARAM_SCALE


def losses(out, b):
    l_sq = (out["theta"] - b["theta"]).abs().mean()
    l_hand = (out["joints"] - b["joints"]).abs().mean() / 100.0 + \
        ((out["hand_params"] - b["params"]).abs() * param_scale()).mean()
    l_noun = F.cross_entropy(out["noun_logits"], b["noun"])
    l_verb = F.cross_entropy(out["verb_logits"], b["verb"])
    l_action = F.cross_entropy(out["action_logits"], b["action"])
    total = l_sq + l_hand + l_noun + l_verb + l_action
    return total, {"sq": l_sq.item(), "hand": l_hand.item(), "noun": l_noun.item(), "verb": l_verb.item(),
                   "action": l_action.item(), "total": total.item()}


def freeze_batchnorm(model):
    for m in model.modules():
        if isinstance(m, torch.nn.BatchNorm2d):
            m.eval()


def recalibrate(model, data, frames, gen):
    """BN running statistics from `frames` random training frames (float64, one pass)."""
    idx = torch.randint(len(data), (frames,), generator=gen)
    t = torch.randint(model.T, (frames,), generator=gen)
    x = model.normalise(data.clip[idx, t])
    calibrate_batchnorm(model.backbone, x)


@torch.no_grad()
def evaluate(model, data, batch, limit=None):
    model.eval()
    n = len(data) if limit is None else min(limit, len(data))
    hits = {"action": 0, "verb": 0, "noun": 0}
    err_sum, err_count, theta_abs = 0.0, 0, 0.0
    for start in range(0, n, batch):
        b = data.batch(range(start, min(n, start + batch)))
        out = model(b["clip"], torch.full((len(b["verb"]),), model.T))
        for k in hits:
            hits[k] += int((out[f"{k}_logits"].argmax(-1) == b[k]).sum())
        err = (out["joints"] - b["joints"]).norm(dim=-1)  # [B,T,2,21] mm
        err_sum += float(err.sum())
        err_count += err.numel()
        theta_abs += float((out["theta"] - b["theta"]).abs().mean(-1).sum())
    return {"clips": n, "top1_action": hits["action"] / n, "top1_verb": hits["verb"] / n,
            "top1_noun": hits["noun"] / n, "mepe_mm": err_sum / max(err_count, 1), "theta_l1": theta_abs / n}


def lr_at(step, total, base, warmup):
    if step < warmup:
        return base * (step + 1) / warmup
    return base * 0.5 * (1.0 + math.cos(math.pi * (step - warmup) / max(1, total - warmup)))


def parse(argv):
    p = argparse.ArgumentParser(description="Train SQ-HOI on a sqhoi-synth split (docs/synthetic.md).")
    p.add_argument("--config", required=True)
    p.add_argument("--data", required=True, help="sqhoi-synth dataset directory (splits/, clips/)")
    p.add_argument("--split", default="S0")
    p.add_argument("--out", help="write model.safetensors, config.json, metrics.json here")
    p.add_argument("--epochs", type=float, default=12.0)
    p.add_argument("--max-steps", type=int, default=0, help="stop after this many steps (0: epochs decide)")
    p.add_argument("--batch", type=int, default=4)
    p.add_argument("--lr", type=float, default=5e-4)
    p.add_argument("--warmup", type=int, default=100)
    p.add_argument("--seed", type=int, default=1, help="initialisation and data order")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--log-every", type=int, default=10)
    p.add_argument("--bn", choices=("frozen", "train"), default="frozen",
                   help="frozen: eval statistics, recalibrated every epoch (MODEL.md); train: batch statistics")
    p.add_argument("--bn-frames", type=int, default=64, help="frames for the per-epoch BN recalibration")
    p.add_argument("--eval-limit", type=int, default=0, help="evaluate on the first N test clips (0: all)")
    p.add_argument("--max-minutes", type=float, default=0,
                   help="time budget: at steps 50 and 300 the step count shrinks to fit (0: none); with --state "
                        "the schedule stays fixed and the run pauses instead (state written, exit status 3)")
    p.add_argument("--state", help="resumable run: write DIR/state.pt (model, optimizer, step, data order, RNG)")
    p.add_argument("--state-minutes", type=float, default=10.0, help="write the state this often (with --state)")
    p.add_argument("--resume", action="store_true", help="continue from DIR/state.pt if it exists (with --state)")
    p.add_argument("--train-limit", type=int, default=0, help="use the first N training clips (0: all)")
    return p.parse_args(argv)


# Arguments that define the schedule and the data: a resumed run must use the values the state was written with.
SCHEDULE_ARGS = ("config", "split", "epochs", "max_steps", "batch", "lr", "warmup", "seed", "bn", "bn_frames",
                 "train_limit")
PAUSED = 3  # exit status of a run that stopped at its --max-minutes budget with --state


def save_state(path, model, opt, gen, loop, history, args):
    """Atomic: a kill while writing leaves the previous state."""
    blob = {"args": {k: getattr(args, k) for k in SCHEDULE_ARGS}, "data": args.data,
            "model": model.state_dict(), "opt": opt.state_dict(), "gen": gen.get_state(),
            "torch_rng": torch.get_rng_state(), "loop": loop, "history": history}
    tmp = path + ".tmp"
    torch.save(blob, tmp)
    os.replace(tmp, path)


def load_state(path, model, opt, gen, args):
    blob = torch.load(path)
    for k in SCHEDULE_ARGS:
        if blob["args"][k] != getattr(args, k):
            raise SystemExit(f"train: {path} was written with --{k.replace('_', '-')} {blob['args'][k]}, "
                             f"this run has {getattr(args, k)}")
    model.load_state_dict(blob["model"])
    opt.load_state_dict(blob["opt"])
    gen.set_state(blob["gen"])
    torch.set_rng_state(blob["torch_rng"])
    return blob["loop"], blob["history"]


def main(argv=None):
    args = parse(argv)
    if args.resume and not args.state:
        raise SystemExit("train: --resume needs --state DIR")
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    cfg = load_config(args.config)
    with open(os.path.join(args.data, "splits", f"{args.split}.json")) as f:
        split = json.load(f)
    train_files = split["train"][: args.train_limit or None]
    t0 = time.time()
    train = ClipSet(args.data, train_files, cfg)
    test = ClipSet(args.data, split["test"][: args.eval_limit or None], cfg)
    print(f"train: {len(train)} training / {len(test)} test clips of {args.split} loaded in {time.time() - t0:.1f} s",
          flush=True)

    model = random_init(SQHOI(cfg), args.seed)
    gen = torch.Generator().manual_seed(args.seed)
    opt = torch.optim.Adam(model.parameters(), lr=args.lr)
    steps_per_epoch = max(1, len(train) // args.batch)
    total = args.max_steps or int(math.ceil(args.epochs * steps_per_epoch))
    print(f"train: {total} steps ({total / steps_per_epoch:.2f} epochs of {steps_per_epoch}), batch {args.batch}, "
          f"lr {args.lr}, {args.threads} thread(s)", flush=True)
    # loop: where the schedule stands; `order` is the current epoch's data order, `pos` its next batch.
    command = " ".join(["models/sqhoi/train.py"] + (argv if argv is not None else sys.argv[1:]))
    loop = {"step": 0, "total": total, "pos": 0, "order": None, "train_seconds": 0.0, "commands": []}
    history = []
    state_path = os.path.join(args.state, "state.pt") if args.state else None
    if state_path:
        os.makedirs(args.state, exist_ok=True)
        if args.resume and os.path.exists(state_path):
            loop, history = load_state(state_path, model, opt, gen, args)
            print(f"train: resumed from {state_path} at step {loop['step']}/{loop['total']}", flush=True)
    loop["commands"].append(command)
    total, step0, done0 = loop["total"], loop["step"], loop["train_seconds"]
    start, cpu0 = time.time(), time.process_time()
    last_save, paused = start, False

    def save(step):
        save_state(state_path, model, opt, gen, loop, history, args)
        print(f"train: state at step {step}/{total} written to {state_path}", flush=True)

    while loop["step"] < total and not paused:
        if loop["pos"] == 0:  # a new epoch
            if args.bn == "frozen":
                recalibrate(model, train, args.bn_frames, gen)
            loop["order"] = torch.randperm(len(train), generator=gen)
        order = loop["order"]
        while loop["step"] < total:
            i, step = loop["pos"], loop["step"]
            b = train.batch(order[i * args.batch:(i + 1) * args.batch])
            for g in opt.param_groups:
                g["lr"] = lr_at(step, total, args.lr, args.warmup)
            model.train()
            if args.bn == "frozen":
                freeze_batchnorm(model)
            out = model(b["clip"], torch.full((len(b["verb"]),), model.T))
            loss, parts = losses(out, b)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
            opt.step()
            step = loop["step"] = step + 1
            loop["pos"] = i + 1 if i + 1 < steps_per_epoch else 0  # 0: the next step starts an epoch
            history.append(parts)
            el = time.time() - start
            loop["train_seconds"] = done0 + el
            if args.max_minutes and not state_path and step in (50, 300):  # shrink to the measured speed
                fit = step + int((args.max_minutes * 60 - el) / (el / step))
                if fit < total:
                    print(f"train: {total} steps do not fit in {args.max_minutes} min; schedule shortened to {fit}",
                          flush=True)
                    total = loop["total"] = max(step, fit)
            if step % args.log_every == 0 or step == total:
                recent = history[-args.log_every:]
                avg = {k: sum(h[k] for h in recent) / len(recent) for k in parts}
                rate, cpu = el / (step - step0), (time.process_time() - cpu0) / (step - step0)
                print(f"step {step}/{total} epoch {step / steps_per_epoch:.2f} loss {avg['total']:.3f} "
                      f"(sq {avg['sq']:.3f} hand {avg['hand']:.3f} noun {avg['noun']:.3f} verb {avg['verb']:.3f} "
                      f"action {avg['action']:.3f}) {rate:.2f} s/step (cpu {cpu:.2f}), "
                      f"eta {(total - step) * rate / 60:.1f} min", flush=True)
            if state_path:
                paused = bool(args.max_minutes) and el >= args.max_minutes * 60 and step < total
                if paused or time.time() - last_save >= args.state_minutes * 60:
                    save(step)
                    last_save = time.time()
                if paused:
                    break
            if loop["pos"] == 0:  # end of the epoch
                break
    step = loop["step"]
    if paused:
        print(f"train: paused at step {step}/{total} after {args.max_minutes} min; continue with --resume", flush=True)
        return None, history
    if state_path and step > step0:
        save(step)  # the finished schedule: a later --resume only evaluates and exports
    train_time = loop["train_seconds"]
    model.eval()
    metrics = evaluate(model, test, args.batch)
    metrics.update({"split": args.split, "steps": step, "epochs": step / steps_per_epoch, "train_clips": len(train),
                    "train_seconds": round(train_time, 1), "seconds_per_step": round(train_time / max(step, 1), 3),
                    "first_loss": history[0]["total"] if history else None,
                    "last_loss": sum(h["total"] for h in history[-20:]) / max(1, len(history[-20:])),
                    "command": command})
    if len(loop["commands"]) > 1:
        metrics["sessions"] = loop["commands"]
    print("test: " + json.dumps(metrics), flush=True)
    if args.out:
        write_checkpoint(model, args.out, args.config)
        with open(os.path.join(args.out, "metrics.json"), "w") as f:
            json.dump(metrics, f, indent=1, sort_keys=True)
            f.write("\n")
    return metrics, history


if __name__ == "__main__":
    sys.exit(PAUSED if main()[0] is None else 0)
