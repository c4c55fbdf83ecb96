"""retarget.py: a checkpoint carried to a config with a longer window (same N) keeps every tensor, and its hand
MLP predicts, for frame f of a window, what the source predicts for frame f // r; other changes are refused."""
import json
import os
import tempfile
import unittest

import numpy as np
import torch

import support
from sqhoi import export, retarget, safetensors_io
from sqhoi.config import load_config
from sqhoi.model import SQHOI

TINY = os.path.join(support.ROOT, "tests", "synth", "tiny_config.json")  # T 4, window 2, 32 px: N = 2


class RetargetTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.src = os.path.join(self.tmp.name, "src")
        export.main(["--config", TINY, "--random-init", "--seed", "4", "--out", self.src])

    def tearDown(self):
        self.tmp.cleanup()

    def config(self, **change):
        cfg = dict(load_config(TINY), **change)
        path = os.path.join(self.tmp.name, f"cfg{len(os.listdir(self.tmp.name))}.json")
        with open(path, "w") as f:
            json.dump(cfg, f)
        return path

    def test_longer_window_repeats_each_frames_hand_rows(self):
        dst_cfg = self.config(name="tiny_long", frames=12, window=6, image_size=48)  # N = 2, r = 3
        out = os.path.join(self.tmp.name, "dst")
        retarget.main(["--checkpoint", self.src, "--config", dst_cfg, "--out", out])
        a = safetensors_io.read(os.path.join(self.src, "model.safetensors"))
        b = safetensors_io.read(os.path.join(out, "model.safetensors"))
        self.assertEqual(sorted(a), sorted(b))
        for name in a:
            if not name.startswith("hand_mlp.fc3."):
                self.assertTrue(np.array_equal(a[name], b[name]), name)
        self.assertEqual(b["hand_mlp.fc3.weight"].shape, (6 * 122, a["hand_mlp.fc3.weight"].shape[1]))

        src_model, dst_model = SQHOI(load_config(TINY)).eval(), SQHOI(load_config(dst_cfg)).eval()
        export.load_state(src_model, os.path.join(self.src, "model.safetensors"))
        export.load_state(dst_model, os.path.join(out, "model.safetensors"))
        x = torch.randn(3, 2, load_config(TINY)["d_model"])
        with torch.no_grad():
            ys = src_model.hand_mlp(x).reshape(3, 2, 2, 122)   # [B, N, t 2, 2 x 61]
            yd = dst_model.hand_mlp(x).reshape(3, 2, 6, 122)   # [B, N, t 6, 2 x 61]
        for f in range(6):
            torch.testing.assert_close(yd[:, :, f], ys[:, :, f // 3], rtol=0, atol=1e-6)

    def test_other_changes_are_refused(self):
        cases = {"d_model": (self.config(d_model=32, heads=2), "'d_model'"),
                 "segments": (self.config(frames=8, window=2), "segments"),
                 "window": (self.config(frames=6, window=3), "not a multiple")}
        for what, (cfg, needle) in cases.items():
            with self.assertRaises(SystemExit, msg=what) as ctx:
                retarget.main(["--checkpoint", self.src, "--config", cfg, "--out", os.path.join(self.tmp.name, "x")])
            self.assertIn(needle, str(ctx.exception), what)
            self.assertFalse(os.path.exists(os.path.join(self.tmp.name, "x", "model.safetensors")), what)


if __name__ == "__main__":
    unittest.main()
