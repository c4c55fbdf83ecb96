import unittest

import torch

import support
from sqhoi import fake_quant_sim as sim


def features(seed, model, batch):
    g = torch.Generator().manual_seed(seed)
    return torch.rand(batch, model.T, model.cfg["backbone_widths"][3], generator=g) * 2.0


def calibrated(bits, model, x, valid, scale=1.0):
    q = sim.Quantizer(bits, scale)
    with torch.no_grad():
        sim.Temporal(model, q, True)(x, valid)
    q.calibrating = False
    return q


class FakeQuantSimTest(unittest.TestCase):
    def setUp(self):
        self.model = support.edge_model()
        self.x = features(1, self.model, 2)
        self.valid = torch.tensor([self.model.T, self.model.T // 2 + 1])  # one warm-up clip: the masks matter

    def test_unquantized_trace_is_the_models_temporal_forward(self):
        with torch.no_grad():
            ref = self.model.temporal(self.x, self.valid)
            out = sim.Temporal(self.model, sim.FLOAT, False)(self.x, self.valid)
        for k in ("theta_raw", "theta", "hand_params", "noun_logits", "verb_logits", "action_logits"):
            torch.testing.assert_close(out[k], ref[k], atol=1e-4, rtol=1e-4, msg=k)

    def test_smoothing_keeps_the_float_math(self):
        smooth = sim.smoothing_scales(self.model, self.x, self.valid)
        self.assertEqual(len(smooth), 2 * 2 * 2 + 2 * 2 * 3)  # 2 encoders x 2 layers x norm1-2, 2 decoders x 2 x norm1-3
        self.assertTrue(any((s - 1).abs().max() > 0.1 for s in smooth.values()))
        with torch.no_grad():
            ref = self.model.temporal(self.x, self.valid)
            out = sim.Temporal(self.model, sim.FLOAT, False, smooth)(self.x, self.valid)
        for k in ("theta_raw", "hand_params", "noun_logits", "verb_logits", "action_logits"):
            torch.testing.assert_close(out[k], ref[k], atol=1e-3, rtol=1e-3, msg=k)

    def test_accumulator_bounds_cover_every_layer_within_the_code_range(self):
        rows = sim.int16_accumulator_bounds(self.model)
        convs = len(sim.folded_convs(self.model.backbone))
        linears = sum(isinstance(m, torch.nn.Linear) for n, m in self.model.named_modules() if not n.startswith("backbone"))
        self.assertEqual(len(rows), convs + linears)
        self.assertEqual(rows, sorted(rows, reverse=True))
        for bound, name, k in rows:
            self.assertGreaterEqual(bound, 127, name)  # every channel's largest weight is code 127
            self.assertLessEqual(bound, 127 * k, name)
        codes, _ = sim.int8_codes(torch.tensor([[0.5, -1.0, 0.25], [2.0, 0.0, -0.01]]))
        self.assertTrue(torch.equal(codes, torch.tensor([[64.0, -127.0, 32.0], [127.0, 0.0, -1.0]])))

    def test_int8_error_is_at_most_half_a_step_inside_the_calibrated_range(self):
        q = sim.Quantizer(lambda n: 8)
        x = torch.linspace(-3.0, 5.0, 1001)
        self.assertTrue(torch.equal(q("t", x), x))  # the calibration pass passes values through
        q.calibrating = False
        step = 8.0 / 255
        self.assertLessEqual((q("t", x) - x).abs().max().item(), step / 2 + 1e-6)
        self.assertAlmostEqual(q("t", torch.tensor([100.0])).item(), 5.0, delta=step)  # saturates

    def test_int16_activations_track_float_closer_than_int8(self):
        with torch.no_grad():
            ref = self.model.temporal(self.x, self.valid)
            err = {}
            for bits in (8, 16):
                q = calibrated(lambda n, b=bits: b, self.model, self.x, self.valid, 1.5 if bits == 16 else 1.0)
                out = sim.Temporal(self.model, q, True)(self.x, self.valid)
                err[bits] = (out["action_logits"] - ref["action_logits"]).pow(2).mean().item()
        self.assertGreater(err[8], 0.0)
        self.assertLess(err[16], err[8] / 4)


if __name__ == "__main__":
    unittest.main()
