#!/usr/bin/python3
"""Noun and verb confusion matrices of a checkpoint on a sqhoi-synth split's test clips (docs/synthetic.md).

  /usr/bin/python3 models/sqhoi/confusion.py --checkpoint models/trained/edge --data DIR [--split S0]
Rows are the true label, columns the prediction; the last column is the per-row recall.
"""
import argparse
import json
import os
import sys

if __package__ in (None, ""):  # run as a script: make `import sqhoi` work
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from sqhoi.config import load_config  # noqa: E402
from sqhoi.export import load_state  # noqa: E402
from sqhoi.model import SQHOI  # noqa: E402
from sqhoi.train import ClipSet  # noqa: E402


def confusion(truth, pred, n):
    m = np.zeros((n, n), dtype=np.int64)
    np.add.at(m, (truth, pred), 1)
    return m


def print_matrix(title, names, m):
    width = max(len(n) for n in names)
    print(f"{title} (rows true, columns predicted), top-1 {np.trace(m) / max(1, m.sum()):.3f}")
    print(" " * (width + 1) + " ".join(f"{n[:5]:>5}" for n in names) + "  recall")
    for i, n in enumerate(names):
        print(f"{n:>{width}} " + " ".join(f"{v:5d}" for v in m[i]) + f"  {m[i, i] / max(1, m[i].sum()):.2f}")


@torch.no_grad()
def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--checkpoint", required=True, help="directory with model.safetensors and config.json")
    p.add_argument("--data", required=True, help="sqhoi-synth dataset directory (splits/, clips/)")
    p.add_argument("--split", default="S0")
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    cfg = load_config(os.path.join(args.checkpoint, "config.json"))
    with open(os.path.join(args.data, "splits", f"{args.split}.json")) as f:
        test = ClipSet(args.data, json.load(f)["test"], cfg)
    model = SQHOI(cfg)
    load_state(model, os.path.join(args.checkpoint, "model.safetensors"))
    model.eval()
    nouns, verbs = [], []
    for start in range(0, len(test), args.batch):
        b = test.batch(range(start, min(len(test), start + args.batch)))
        out = model(b["clip"], torch.full((len(b["verb"]),), model.T))
        nouns.append(out["noun_logits"].argmax(-1))
        verbs.append(out["verb_logits"].argmax(-1))
    print(f"{args.split} test, {len(test)} clips, checkpoint {args.checkpoint}")
    print_matrix("noun", cfg["nouns"], confusion(test.noun.numpy(), torch.cat(nouns).numpy(), len(cfg["nouns"])))
    print_matrix("verb", cfg["verbs"], confusion(test.verb.numpy(), torch.cat(verbs).numpy(), len(cfg["verbs"])))


if __name__ == "__main__":
    main()
