"""Resumable training: one uninterrupted run and the same schedule cut into one-step sessions (--state, a
--max-minutes budget that pauses after every step, --resume) must give the same weights, bit for bit. The cuts fall
mid-epoch and on epoch boundaries, where BatchNorm recalibration and the data order draw from the RNG.
Needs SQHOI_SYNTH (the sqhoi-synth binary; ctest sets it)."""
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "models"))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from sqhoi import safetensors_io, train  # noqa: E402

CONFIG = os.path.join(HERE, "tiny_config.json")
STEPS = 8  # 8 training clips, batch 4: 2 steps per epoch, so 4 epochs


@unittest.skipUnless(os.environ.get("SQHOI_SYNTH"), "SQHOI_SYNTH (path of sqhoi-synth) not set")
class TrainResume(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        torch.set_num_threads(1)
        cls.tmp = tempfile.TemporaryDirectory(dir=os.environ.get("SQHOI_TMP"))
        cls.data = os.path.join(cls.tmp.name, "data")
        subprocess.run([os.environ["SQHOI_SYNTH"], "dataset", "--config", CONFIG, "--out", cls.data,
                        "--train-per-action", "1", "--test-per-action", "1", "--seed", "5"],
                       check=True, capture_output=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def args(self, out, *extra):
        return ["--config", CONFIG, "--data", self.data, "--split", "S0", "--out", out, "--max-steps", str(STEPS),
                "--batch", "4", "--lr", "2e-3", "--warmup", "3", "--train-limit", "8", "--eval-limit", "4",
                "--log-every", "100", "--bn-frames", "8", "--seed", "3", *extra]

    def test_one_step_sessions_match_one_run(self):
        straight = os.path.join(self.tmp.name, "straight")
        ref_metrics, ref_history = train.main(self.args(straight))

        cut, state = os.path.join(self.tmp.name, "cut"), os.path.join(self.tmp.name, "state")
        # A budget of 1e-9 minutes pauses after every step: STEPS - 1 paused sessions, then the last one finishes.
        for session in range(STEPS):
            metrics, history = train.main(self.args(cut, "--state", state, "--resume", "--max-minutes", "1e-9"))
            self.assertEqual(len(history), session + 1)
            if session < STEPS - 1:
                self.assertIsNone(metrics, f"session {session} should pause")
                self.assertFalse(os.path.exists(os.path.join(cut, "model.safetensors")))
        self.assertIsNotNone(metrics)
        self.assertEqual(len(metrics["sessions"]), STEPS)
        self.assertEqual(history, ref_history)

        a = safetensors_io.read(os.path.join(straight, "model.safetensors"))
        b = safetensors_io.read(os.path.join(cut, "model.safetensors"))
        self.assertEqual(sorted(a), sorted(b))
        for name in a:
            self.assertTrue(np.array_equal(a[name], b[name]), name)
        for key in ("top1_action", "top1_verb", "top1_noun", "mepe_mm", "theta_l1", "steps", "first_loss",
                    "last_loss"):
            self.assertEqual(metrics[key], ref_metrics[key], key)

    def test_resume_refuses_another_schedule(self):
        state = os.path.join(self.tmp.name, "state_lr")
        out = os.path.join(self.tmp.name, "out_lr")
        metrics, _ = train.main(self.args(out, "--state", state, "--resume", "--max-minutes", "1e-9"))
        self.assertIsNone(metrics)
        args = self.args(out, "--state", state, "--resume")
        args[args.index("--lr") + 1] = "1e-3"
        with self.assertRaisesRegex(SystemExit, "--lr 0.002"):
            train.main(args)


if __name__ == "__main__":
    unittest.main()
