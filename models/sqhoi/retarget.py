#!/usr/bin/python3
"""Carries a checkpoint to another config of the same network (docs/synthetic.md, "Paper width"): the paper-width
model trained at 64x64, T = 16, window 2 becomes a paper-config checkpoint (256x256, T = 128, window 16).

  /usr/bin/python3 models/sqhoi/retarget.py --checkpoint build/release/paper_64 --config models/configs/paper.json \\
      --out DIR

Image size and T may differ; every other config field and the segment count N must match. Every tensor keeps its
value except the hand MLP's last layer, which predicts t frames per segment: the target window must be a multiple
r of the source's, and each source frame's 2 x 61 output rows are repeated r times (frame f of a target window
gets the source's frame f // r). Writes DIR/model.safetensors and DIR/config.json through the exporter.
"""
import argparse
import os
import sys

if __package__ in (None, ""):  # run as a script: make `import sqhoi` work
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from sqhoi import safetensors_io  # noqa: E402
from sqhoi.config import load_config, segments  # noqa: E402
from sqhoi.export import load_tensors, write_checkpoint  # noqa: E402
from sqhoi.model import HAND_PARAMS, SQHOI  # noqa: E402

FREE = ("name", "frames", "window", "image_size")  # fields a retarget may change (frames and window: N kept)
PER_FRAME = ("hand_mlp.fc3.weight", "hand_mlp.fc3.bias")


def retarget_state(state, src, dst):
    """state: name -> array of a `src` checkpoint; returns the `dst` checkpoint's arrays."""
    for key in src:
        if key not in FREE and src[key] != dst.get(key):
            raise SystemExit(f"retarget: config field '{key}' differs ({src[key]} vs {dst.get(key)}); only "
                             f"{', '.join(FREE)} may")
    if segments(src) != segments(dst):
        raise SystemExit(f"retarget: segments N = frames / window differ ({segments(src)} vs {segments(dst)})")
    if dst["window"] % src["window"] != 0:
        raise SystemExit(f"retarget: window {dst['window']} is not a multiple of {src['window']}")
    r = dst["window"] // src["window"]
    out = {}
    for name, a in state.items():
        if name in PER_FRAME:  # rows [t, 2 hands x 61] -> each frame repeated r times
            rows = a.reshape(src["window"], 2 * HAND_PARAMS, *a.shape[1:])
            a = np.repeat(rows, r, axis=0).reshape(dst["window"] * 2 * HAND_PARAMS, *a.shape[1:])
        out[name] = a
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description="Carry a checkpoint to another config of the same network.")
    p.add_argument("--checkpoint", required=True, help="DIR with model.safetensors and config.json")
    p.add_argument("--config", required=True, help="target config (models/configs/<name>.json)")
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)
    src = load_config(os.path.join(args.checkpoint, "config.json"))
    dst = load_config(args.config)
    path = os.path.join(args.checkpoint, "model.safetensors")
    state = retarget_state(safetensors_io.read(path), src, dst)
    model = SQHOI(dst)
    load_tensors(model, {k: torch.from_numpy(v.copy()) for k, v in state.items()}, path)  # names, shapes checked
    write_checkpoint(model.eval(), args.out, args.config)
    print(f"retarget: {args.checkpoint} ({src['name']}) -> {args.out} ({dst['name']}), hand rows x "
          f"{dst['window'] // src['window']}")


if __name__ == "__main__":
    torch.set_num_threads(1)
    main()
