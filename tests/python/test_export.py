import filecmp
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import torch

import support
from sqhoi import export, safetensors_io
from sqhoi.config import load_config

EDGE = support.config_path("edge")
FIXTURES = os.path.join(support.ROOT, "tests", "fixtures")


def expected_names(cfg):
    """The state_dict names of docs/formats.md, built from the config independently of the model code."""
    names = ["backbone.conv1.weight"] + [f"backbone.bn1.{s}" for s in ("weight", "bias", "running_mean", "running_var")]
    for stage in range(1, 5):
        for block in range(cfg["backbone_blocks"][stage - 1]):
            p = f"backbone.layer{stage}.{block}"
            names += [f"{p}.conv1.weight", f"{p}.conv2.weight"]
            names += [f"{p}.{bn}.{s}" for bn in ("bn1", "bn2") for s in ("weight", "bias", "running_mean", "running_var")]
            if block == 0 and stage > 1:
                names += [f"{p}.downsample.0.weight"] + [f"{p}.downsample.1.{s}" for s in
                                                         ("weight", "bias", "running_mean", "running_var")]
    lin = lambda p: [f"{p}.weight", f"{p}.bias"]  # noqa: E731
    attn = lambda p: sum((lin(f"{p}.{x}") for x in ("q_proj", "k_proj", "v_proj", "out_proj")), [])  # noqa: E731
    enc = lambda p: lin(f"{p}.norm1") + attn(f"{p}.self_attn") + lin(f"{p}.norm2") + lin(f"{p}.ffn.fc1") + lin(f"{p}.ffn.fc2")  # noqa: E731,E501
    dec = lambda p: (lin(f"{p}.norm1") + attn(f"{p}.self_attn") + lin(f"{p}.norm2") + attn(f"{p}.cross_attn")  # noqa: E731
                     + lin(f"{p}.norm3") + lin(f"{p}.ffn.fc1") + lin(f"{p}.ffn.fc2"))
    if cfg["backbone_widths"][3] != cfg["d_model"]:
        names += lin("feat_proj")
    for m in ("app_encoder", "hand_encoder"):
        names += [f"{m}.token"] + lin(f"{m}.norm") + sum((enc(f"{m}.layers.{i}") for i in range(cfg["layers"])), [])
    names += ["geo_decoder.query"] + lin("geo_decoder.norm") + sum((dec(f"geo_decoder.layers.{i}") for i in range(cfg["layers"])), [])
    names += lin("inter_decoder.norm") + sum((dec(f"inter_decoder.layers.{i}") for i in range(cfg["layers"])), [])
    names += lin("sq_head") + lin("noun_head") + lin("verb_head")
    names += sum((lin(f"{m}.fc{i}") for m in ("hand_mlp", "action_mlp") for i in (1, 2, 3)), [])
    return sorted(names)


class ExportTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def export(self, sub, *args):
        out = os.path.join(self.dir, sub)
        export.main(["--config", EDGE, "--out", out, *args])
        return out

    def test_same_seed_gives_byte_identical_files_and_another_seed_does_not(self):
        a, b = self.export("a", "--random-init", "--seed", "5"), self.export("b", "--random-init", "--seed", "5")
        c = self.export("c", "--random-init", "--seed", "6")
        for f in ("model.safetensors", "config.json"):
            self.assertTrue(filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False), f)
        self.assertFalse(filecmp.cmp(os.path.join(a, "model.safetensors"), os.path.join(c, "model.safetensors"), shallow=False))
        with open(EDGE, "rb") as f, open(os.path.join(a, "config.json"), "rb") as g:
            self.assertEqual(f.read(), g.read())

    def test_state_dict_round_trip_reproduces_the_checkpoint(self):
        a = self.export("a", "--random-init", "--seed", "5")
        b = self.export("b", "--state-dict", os.path.join(a, "model.safetensors"))
        self.assertTrue(filecmp.cmp(os.path.join(a, "model.safetensors"), os.path.join(b, "model.safetensors"), shallow=False))
        pt = os.path.join(self.dir, "sd.pt")
        torch.save(support.edge_model().state_dict(), pt)
        c = self.export("c", "--state-dict", pt)
        d = self.export("d", "--random-init", "--seed", "3")
        self.assertTrue(filecmp.cmp(os.path.join(c, "model.safetensors"), os.path.join(d, "model.safetensors"), shallow=False))

    def test_f16_state_dict_loads_as_its_exact_float32_values(self):
        a = self.export("a", "--random-init", "--seed", "5")
        tensors = safetensors_io.read(os.path.join(a, "model.safetensors"))
        half = os.path.join(self.dir, "half.safetensors")
        safetensors_io.write(half, {k: v.astype(np.float16) for k, v in tensors.items()})
        back = safetensors_io.read(os.path.join(self.export("b", "--state-dict", half), "model.safetensors"))
        self.assertEqual(sorted(back), sorted(tensors))
        for name, v in tensors.items():
            self.assertEqual(back[name].dtype, np.float32, name)
            self.assertTrue(np.array_equal(back[name], v.astype(np.float16).astype(np.float32)), name)

    def test_f16_export_rounds_every_tensor_and_refuses_values_beyond_f16(self):
        a = self.export("a", "--random-init", "--seed", "5")
        h = self.export("h", "--state-dict", os.path.join(a, "model.safetensors"), "--f16")
        full, half = (safetensors_io.read(os.path.join(d, "model.safetensors")) for d in (a, h))
        self.assertEqual(sorted(half), sorted(full))
        for name, v in full.items():
            self.assertEqual(half[name].dtype, np.float16, name)
            self.assertTrue(np.array_equal(half[name], v.astype(np.float16)), name)
        big = dict(full)
        big["noun_head.bias"] = np.full(8, 7e4, np.float32)
        path = os.path.join(self.dir, "big.safetensors")
        safetensors_io.write(path, big)
        with self.assertRaises(SystemExit) as ctx:
            self.export("big", "--state-dict", path, "--f16")
        self.assertIn("noun_head.bias", str(ctx.exception))
        self.assertFalse(os.path.exists(os.path.join(self.dir, "big", "model.safetensors")))

    def test_bad_state_dicts_are_rejected_with_the_tensor_named(self):
        a = self.export("a", "--random-init")
        tensors = dict(safetensors_io.read(os.path.join(a, "model.safetensors")))
        cases = {"wrong shape": ("sq_head.bias", np.zeros(12, np.float32), "sq_head.bias"),
                 "missing": ("verb_head.weight", None, "verb_head.weight"),
                 "non-finite": ("noun_head.bias", np.full(8, np.nan, np.float32), "noun_head.bias")}
        for what, (name, value, needle) in cases.items():
            bad = dict(tensors)
            if value is None:
                del bad[name]
            else:
                bad[name] = value
            path = os.path.join(self.dir, "bad.safetensors")
            safetensors_io.write(path, bad)
            with self.assertRaises(SystemExit, msg=what) as ctx:
                self.export("bad", "--state-dict", path)
            self.assertIn(needle, str(ctx.exception), what)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "bad", "model.safetensors")))

    def test_checkpoint_names_dtypes_and_shapes_follow_the_interface(self):
        cfg = load_config(EDGE)
        tensors = safetensors_io.read(os.path.join(self.export("a", "--random-init"), "model.safetensors"))
        self.assertEqual(sorted(tensors), expected_names(cfg))
        self.assertTrue(all(t.dtype == np.dtype("<f4") for t in tensors.values()))
        d, N, t = cfg["d_model"], cfg["frames"] // cfg["window"], cfg["window"]
        shapes = {"backbone.conv1.weight": (16, 3, 7, 7), "sq_head.weight": (11, N * d), "geo_decoder.query": (N, d),
                  "app_encoder.token": (1, d), "hand_mlp.fc3.weight": (t * 2 * 61, d),
                  "noun_head.weight": (len(cfg["nouns"]), 11 + d), "verb_head.weight": (len(cfg["verbs"]), 2 * d),
                  "action_mlp.fc3.weight": (len(cfg["actions"]), d), "app_encoder.layers.0.ffn.fc1.weight": (cfg["ffn"], d),
                  "backbone.layer2.0.downsample.0.weight": (32, 16, 1, 1)}
        for name, shape in shapes.items():
            self.assertEqual(tensors[name].shape, shape, name)

    def test_paper_config_needs_feat_proj_only_when_widths_differ(self):
        cfg = dict(load_config(support.config_path("paper")), backbone_widths=[64, 128, 256, 256])
        names = set(support.SQHOI(cfg).state_dict())
        self.assertIn("feat_proj.weight", names)
        self.assertEqual(sorted(n for n in names if not n.endswith("num_batches_tracked")), expected_names(cfg))

    def test_random_init_keeps_activations_in_a_sane_range(self):
        model = support.edge_model()
        stds = []
        hooks = [m.register_forward_hook(lambda m, i, o: stds.append(float(o.std((0, 2, 3)).mean())))
                 for m in model.backbone.modules() if isinstance(m, torch.nn.BatchNorm2d)]
        clip = torch.from_numpy(support.synthetic_clip(11, 16, 96))[None]
        with torch.no_grad():
            taps = model(clip, torch.tensor([16]))
        for h in hooks:
            h.remove()
        self.assertTrue(all(0.2 < s < 3.0 for s in stds), stds)  # BN outputs: per-channel std about gamma
        feats = taps["backbone.features"][0]
        self.assertTrue(0.1 < float(feats.pow(2).mean().sqrt()) < 20.0)
        self.assertGreater(float(feats.std(0).mean()), 0.05)  # frames differ
        for name in ("noun_logits", "verb_logits", "action_logits", "theta", "hand_params"):
            self.assertGreater(float(taps[name].std()), 0.05, name)
        self.assertLess(float(taps["hand_params"][..., :48].abs().max()), 3.0)  # axis-angles stay plausible

    def test_fixtures_are_deterministic(self):
        for sub in ("f1", "f2"):
            export.main(["--config", EDGE, "--random-init", "--fixtures", os.path.join(self.dir, sub),
                         "--hand-fixture", os.path.join(self.dir, sub, "fk.safetensors")])
        for f in ("golden.safetensors", "backbone_layers.safetensors", "manifest.json", "config.json", "fk.safetensors"):
            self.assertTrue(filecmp.cmp(os.path.join(self.dir, "f1", f), os.path.join(self.dir, "f2", f), shallow=False), f)

    def test_committed_edge_and_hand_fixtures_are_current(self):
        out = os.path.join(self.dir, "edge")
        export.main(["--config", EDGE, "--random-init", "--seed", "1", "--out", out, "--fixtures", out,
                     "--hand-fixture", os.path.join(out, "fk.safetensors")])
        for fresh, committed in (("model.safetensors", "edge/model.safetensors"), ("golden.safetensors", "edge/golden.safetensors"),
                                 ("backbone_layers.safetensors", "edge/backbone_layers.safetensors"),
                                 ("fk.safetensors", "hand/fk.safetensors")):
            a = safetensors_io.read(os.path.join(out, fresh))
            b = safetensors_io.read(os.path.join(FIXTURES, committed))
            self.assertEqual(sorted(a), sorted(b), committed)
            for name in a:  # tolerance only for float rounding on another CPU; rerun models/regen_fixtures.sh
                np.testing.assert_allclose(a[name], b[name], rtol=1e-4, atol=1e-4, err_msg=f"{committed}: {name}")

    def test_fixture_checker_passes_committed_edge_and_flags_a_perturbed_tap(self):
        from sqhoi import check_fixtures
        edge = os.path.join(FIXTURES, "edge")
        self.assertEqual(check_fixtures.main(["--checkpoint", edge, "--fixtures", edge]), 0)
        golden = dict(safetensors_io.read(os.path.join(edge, "golden.safetensors")))
        golden["case1.t_geo"] = golden["case1.t_geo"] * np.float32(1.001)
        safetensors_io.write(os.path.join(self.dir, "golden.safetensors"), golden)
        with open(os.path.join(self.dir, "manifest.json"), "w") as f:
            f.write('{"files": {"golden.safetensors": {}}}')
        self.assertEqual(check_fixtures.main(["--checkpoint", edge, "--fixtures", self.dir]), 1)

    def test_cli_help_and_usage_errors(self):
        script = os.path.join(support.MODELS, "sqhoi", "export.py")
        done = subprocess.run([sys.executable, script, "--help"], capture_output=True, text=True)
        self.assertEqual(done.returncode, 0)
        self.assertIn("--random-init", done.stdout)
        done = subprocess.run([sys.executable, script, "--config", EDGE, "--out", self.dir], capture_output=True, text=True)
        self.assertEqual(done.returncode, 2)
        self.assertIn("--random-init or --state-dict", done.stderr)


if __name__ == "__main__":
    unittest.main()
