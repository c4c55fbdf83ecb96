#!/usr/bin/python3
"""Exports an SQ-HOI checkpoint (model.safetensors + config.json) and, optionally, golden fixtures.

  /usr/bin/python3 models/sqhoi/export.py --config models/configs/edge.json --random-init --seed 1 --out DIR
  ... --state-dict trained.pt --out DIR        (torch.save'd state_dict or a .safetensors file)
  ... --state-dict DIR/model.safetensors --out DIR2 --f16   (the same checkpoint at half the size, F16)
  ... --fixtures DIR [--temporal-only] [--hand-fixture FILE]
Formats: docs/formats.md. Same arguments -> byte-identical files.
"""
import argparse
import os
import sys

if __package__ in (None, ""):  # run as a script: make `import sqhoi` work
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import torch  # noqa: E402

from sqhoi import fixtures, safetensors_io  # noqa: E402
from sqhoi.config import load_config  # noqa: E402
from sqhoi.init import random_init  # noqa: E402
from sqhoi.model import SQHOI  # noqa: E402

SKIPPED = ("num_batches_tracked",)


def exported_state(model):
    """state_dict as float32 tensors, without BatchNorm's num_batches_tracked."""
    return {k: v.detach().float().contiguous() for k, v in model.state_dict().items() if not k.endswith(SKIPPED)}


def load_state(model, path):
    if path.endswith(".safetensors"):
        state = {k: torch.from_numpy(v.copy()) for k, v in safetensors_io.read(path).items()}
    else:
        state = torch.load(path, map_location="cpu")
        state = state.get("state_dict", state) if isinstance(state, dict) else state
    load_tensors(model, state, path)


def load_tensors(model, state, source):
    """Every checkpoint tensor, with its exact name and shape (num_batches_tracked may be absent)."""
    try:
        result = model.load_state_dict(state, strict=False)
    except RuntimeError as e:  # shape mismatches
        raise SystemExit(f"export: {source}: {e}")
    missing = [k for k in result.missing_keys if not k.endswith(SKIPPED)]
    if missing or result.unexpected_keys:
        raise SystemExit(f"export: {source}: missing tensors {missing[:5]}, unexpected {result.unexpected_keys[:5]}")


F16_MAX = 65504.0


def write_checkpoint(model, out_dir, config_path, f16=False):
    """f16: every tensor rounded to F16 (half the size; codegen widens it back exactly), refused beyond F16's range."""
    state = exported_state(model)
    for name, t in state.items():
        if not torch.isfinite(t).all():
            raise SystemExit(f"export: tensor '{name}' has non-finite values; nothing written")
        if f16 and t.numel() and float(t.abs().max()) > F16_MAX:
            raise SystemExit(f"export: tensor '{name}' has |values| up to {float(t.abs().max())}, beyond F16's "
                             f"{F16_MAX}; nothing written")
    if f16:
        state = {k: v.half() for k, v in state.items()}
    os.makedirs(out_dir, exist_ok=True)
    safetensors_io.write(os.path.join(out_dir, "model.safetensors"), state)
    with open(config_path, "rb") as src, open(os.path.join(out_dir, "config.json"), "wb") as dst:
        dst.write(src.read())


def build(args):
    torch.set_num_threads(max(1, min(2, torch.get_num_threads())))
    model = SQHOI(load_config(args.config)).eval()
    if args.random_init:
        random_init(model, args.seed)
    else:
        load_state(model, args.state_dict)
    return model.eval()


def parse(argv):
    p = argparse.ArgumentParser(description="Export an SQ-HOI checkpoint and golden fixtures (docs/formats.md).")
    p.add_argument("--config", required=True, help="models/configs/<name>.json")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--random-init", action="store_true", help="deterministic seeded initialisation")
    src.add_argument("--state-dict", help="trained weights: torch.save'd state_dict or .safetensors")
    p.add_argument("--seed", type=int, default=1, help="seed for --random-init (default 1)")
    p.add_argument("--out", help="write DIR/model.safetensors and DIR/config.json")
    p.add_argument("--f16", action="store_true", help="write the checkpoint's tensors as F16 (half the size)")
    p.add_argument("--fixtures", help="write golden fixtures (golden.safetensors, manifest.json, config.json) to DIR")
    p.add_argument("--fixture-seed", type=int, default=7, help="seed of the fixture input clips (default 7)")
    p.add_argument("--temporal-only", action="store_true",
                   help="fixture cases take input.features instead of input.clip; backbone.safetensors "
                        "holds --backbone-frames frames (for the paper config)")
    p.add_argument("--backbone-frames", type=int, default=2)
    p.add_argument("--hand-fixture", help="also write the FK fixture (pose, shape, trans, joints) to FILE")
    args = p.parse_args(argv)
    if not (args.random_init or args.state_dict):
        p.error("one of --random-init or --state-dict is required")
    if not (args.out or args.fixtures or args.hand_fixture):
        p.error("nothing to do: give --out, --fixtures and/or --hand-fixture")
    return args


def main(argv=None):
    args = parse(argv)
    model = build(args)
    source = f"--random-init --seed {args.seed}" if args.random_init else f"--state-dict {args.state_dict}"
    if args.out:
        write_checkpoint(model, args.out, args.config, args.f16)
    if args.fixtures:
        note = f"export.py --config {os.path.basename(args.config)} {source}"
        fixtures.write_golden(model, args.fixtures, args.fixture_seed, args.config, args.temporal_only,
                              args.backbone_frames, note)
    if args.hand_fixture:
        fixtures.write_hand_fixture(args.hand_fixture, args.fixture_seed)


if __name__ == "__main__":
    main()
