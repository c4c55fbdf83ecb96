#!/usr/bin/env python3
"""The bad-input suite (issue: hostile input): one case per class of bad input
a user can give the desktop tools, each run as the user would run it.

Every case must end as documented: a clear error (non-zero exit, the expected
fragment in the output, nothing written where the tool would write) or, where
the input is valid after all, exit 0 with the expected output. A crash (a
signal, a sanitizer report, an uncaught exception) or a hang (TIMEOUT s) fails
the suite whatever the exit code. It prints one table: class, cases, clear
errors, documented successes, crashes, hangs. ctest runs it in the host
preset; under the debug preset (ASan + UBSan + float-cast-overflow) the same
cases run sanitized. The plan gate has its own suite (test_plan_mutation).

Usage: bad_input_suite.py --tool NAME=PATH ... --source SRC --work DIR
(NAME: codegen, golden, parity, demo, synth, render, bench).
"""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
from collections import OrderedDict

TIMEOUT = 240  # seconds per case; a case that runs longer is a hang
CRASH_MARKERS = ("AddressSanitizer", "LeakSanitizer", "runtime error:", "terminate called", "Segmentation fault",
                 "Aborted", "core dumped", "std::bad_alloc", "Assertion")


def read_safetensors(path):
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
        data = f.read()
    return header, bytearray(data)


def write_safetensors(path, header, data):
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + bytes(data))


def nested(depth):
    return "[" * depth + "]" * depth


class Suite:
    def __init__(self, tools, source, work):
        self.tools, self.source, self.work = tools, source, work
        self.rows = OrderedDict()  # class -> [cases, clear, ok, crashes, hangs]
        self.failures = []

    def path(self, *parts):
        return os.path.join(self.work, *parts)

    def write(self, name, text):
        p = self.path(name)
        with open(p, "w" if isinstance(text, str) else "wb") as f:
            f.write(text)
        return p

    def case(self, klass, what, tool, args, expect, outcome="fail", absent=None, one_line=False):
        """Run tools[tool] with args; `expect`: a fragment or a list of fragments, all
        required. outcome "fail" (non-zero exit and `expect` in the
        output) or "ok" (exit 0 and `expect`); `absent`: a path that must not exist
        (or be an empty directory) after; `one_line`: the output is that one line."""
        row = self.rows.setdefault(klass, [0, 0, 0, 0, 0])
        row[0] += 1
        cmd = [self.tools[tool]] + args
        expects = [expect] if isinstance(expect, str) else list(expect)
        try:
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=TIMEOUT, cwd=self.work)
        except subprocess.TimeoutExpired:
            row[4] += 1
            self.failures.append(f"{klass} / {what}: hang (> {TIMEOUT} s): {' '.join(cmd)}")
            return
        out = r.stdout.decode(errors="replace")
        crashed = r.returncode < 0 or r.returncode >= 128 or any(m in out for m in CRASH_MARKERS)
        problem = None
        if crashed:
            row[3] += 1
            problem = f"crash (exit {r.returncode})"
        elif outcome == "fail" and r.returncode == 0:
            problem = "exit 0, expected a clear error"
        elif outcome == "ok" and r.returncode != 0:
            problem = f"exit {r.returncode}, expected 0"
        elif any(e not in out for e in expects):
            problem = f"the output does not say {' and '.join(repr(e) for e in expects)}"
        elif one_line and len(out.strip().splitlines()) != 1:
            problem = "more than the tool's one error line"
        elif absent and os.path.exists(absent) and (not os.path.isdir(absent) or os.listdir(absent)):
            problem = f"{absent} was written"
        if problem:
            tail = "\n    ".join(out.strip().splitlines()[-6:])
            self.failures.append(f"{klass} / {what}: {problem}\n    $ {' '.join(cmd)}\n    {tail}")
            return
        row[1 if outcome == "fail" else 2] += 1
        print(f"  ok: {klass} / {what}: exit {r.returncode}, says {' and '.join(repr(e) for e in expects)}", flush=True)

    def report(self):
        print("\n| class | cases | clear errors | documented successes | crashes | hangs |")
        print("|---|---|---|---|---|---|")
        totals = [0] * 5
        for klass, row in self.rows.items():
            print(f"| {klass} | " + " | ".join(str(v) for v in row) + " |")
            totals = [a + b for a, b in zip(totals, row)]
        print("| **all** | " + " | ".join(str(v) for v in totals) + " |")
        for f in self.failures:
            print("FAILED: " + f, file=sys.stderr)
        return 1 if self.failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tool", action="append", required=True, help="NAME=PATH of a tool executable")
    ap.add_argument("--source", required=True, help="the sqhoi source tree")
    ap.add_argument("--work", required=True, help="scratch directory (recreated)")
    a = ap.parse_args()
    tools = dict(t.split("=", 1) for t in a.tool)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    s = Suite(tools, a.source, a.work)
    src = lambda *p: os.path.join(a.source, *p)
    trained = src("models", "trained", "edge")
    config = os.path.join(trained, "config.json")
    checkpoint = os.path.join(trained, "model.safetensors")
    with open(config) as f:
        base_config = json.load(f)

    def codegen(ckpt, cfg, out):
        return ["--checkpoint", ckpt, "--config", cfg, "--out", s.path(out), "--quiet"]

    # Deep JSON: rejected by depth before any recursion (10k levels overflowed the stack).
    deep = s.write("deep_config.json", '{"name": ' + nested(10000) + "}")
    s.case("deep JSON nesting", "config.json 10k levels", "codegen", codegen(checkpoint, deep, "out_deep"),
           "JSON nested deeper than", absent=s.path("out_deep"))
    deep_header = ('{"w": {"dtype": "F32", "shape": ' + nested(10000) + ', "data_offsets": [0, 4]}}').encode()
    deep_header += b" " * (-len(deep_header) % 8)
    deep_st = s.write("deep.safetensors", struct.pack("<Q", len(deep_header)) + deep_header + b"\0" * 4)
    s.case("deep JSON nesting", "safetensors header 10k levels (--clip)", "demo", ["--clip", deep_st],
           "JSON nested deeper than")
    s.case("deep JSON nesting", "safetensors header 10k levels (parity --clips)", "parity", ["--clips", deep_st],
           "JSON nested deeper than")

    # Numbers in files: type, integrality and range before use.
    for what, field, value, expect in [
        ("config layers 2^31-1", "layers", 2147483647, "layers"),
        ("config image_size 10^9", "image_size", 1000000000, "image_size"),
        ("config backbone_blocks huge", "backbone_blocks", [2, 2, 2, 1000000000], "backbone_blocks"),
        ("config frames 16.9", "frames", 16.9, "frames"),
    ]:
        c = dict(base_config)
        c[field] = value
        p = s.write(f"config_{field}.json", json.dumps(c))
        s.case("numbers in files", what, "codegen", codegen(checkpoint, p, f"out_{field}"), expect,
               absent=s.path(f"out_{field}"))
    synth_cfg = {"name": "bad", "frames": 1e30, "image_size": 16, "verbs": ["a"], "nouns": ["b"], "actions": [[0, 0]]}
    p = s.write("synth_frames.json", json.dumps(synth_cfg))
    s.case("numbers in files", "synth config frames 1e30", "synth",
           ["clip", "--config", p, "--out", s.path("clip_1e30.safetensors")], "frames: expected an integer",
           absent=s.path("clip_1e30.safetensors"))
    synth_cfg["frames"] = 16.9
    p = s.write("synth_frames_fraction.json", json.dumps(synth_cfg))
    s.case("numbers in files", "synth config frames 16.9", "synth",
           ["clip", "--config", p, "--out", s.path("clip_169.safetensors")], "frames: expected an integer",
           absent=s.path("clip_169.safetensors"))

    # Not a regular file where a file is expected.
    os.makedirs(s.path("a_directory"))
    s.case("wrong kind of file", "directory as checkpoint", "codegen",
           codegen(s.path("a_directory"), config, "out_dir"), "is a directory, not a file", absent=s.path("out_dir"))
    s.case("wrong kind of file", "directory as clip", "demo", ["--clip", s.path("a_directory")],
           "is a directory, not a file")
    s.case("wrong kind of file", "/dev/zero as config", "codegen", codegen(checkpoint, "/dev/zero", "out_dev"),
           "is not a regular file", absent=s.path("out_dev"))
    s.case("wrong kind of file", "missing checkpoint", "golden",
           ["--config", config, "--checkpoint", s.path("missing.safetensors"), "--stream-frames", "1"],
           "missing.safetensors")

    # Bad numbers in weights: named by tensor and element, and no package written.
    header, data = read_safetensors(checkpoint)
    for what, tensor, element, value, expect in [
        ("NaN weight", "backbone.conv1.weight", 5, float("nan"), "nan"),
        ("Inf bias", "action_mlp.fc1.bias", 2, float("inf"), "inf"),
        ("denormal weight", "backbone.layer1.0.conv1.weight", 7, 1e-40, "is denormal"),
        ("negative BN variance", "backbone.bn1.running_var", 1, -0.5, "is a negative variance"),
    ]:
        d = bytearray(data)
        begin = header[tensor]["data_offsets"][0] + 4 * element
        d[begin:begin + 4] = struct.pack("<f", value)
        ckpt = s.path(f"{tensor}.safetensors")
        write_safetensors(ckpt, header, d)
        out = "out_" + what.replace(" ", "_")
        s.case("bad numbers in weights", what, "codegen", codegen(ckpt, config, out),
               (f"tensor '{tensor}'", f"element {element}", expect), absent=s.path(out))

    # Flags: range, type, finiteness; nothing PASSes having checked nothing.
    s.case("flags", "parity --synthetic -1", "parity", ["--synthetic", "-1"], "not in range 0 to 100000")
    s.case("flags", "parity NaN threshold", "parity", ["--synthetic", "1", "--min-logit-cosine", "nan"],
           "not a finite number: nan")
    s.case("flags", "parity missing dataset", "parity", ["--dataset", s.path("no_dataset"), "--limit", "1"],
           "no_dataset")
    s.case("flags", "parity without thresholds says so", "parity",
           ["--synthetic", "1", "--synthetic-valid", "1", "--show", "0"], "nothing checked", outcome="ok")
    s.case("flags", "parity names what it checked", "parity",
           ["--synthetic", "1", "--synthetic-valid", "1", "--show", "0", "--min-logit-cosine", "0.1"],
           "(checked: min-logit-cosine)", outcome="ok")
    s.case("flags", "demo --frames abc", "demo", ["--frames", "abc"], "not in range 0 to 1000000")
    s.case("flags", "synth --train-per-action 2^31-1", "synth",
           ["dataset", "--out", s.path("ds"), "--train-per-action", "2147483647"], "not in range 0 to 100000",
           absent=s.path("ds"))
    s.case("flags", "bench --frames -5", "bench", ["--frames", "-5"], "--frames")
    s.case("flags", "golden --stream-frames -3", "golden",
           ["--config", config, "--checkpoint", checkpoint, "--stream-frames", "-3"], "not in range 0 to 1000000")
    s.case("flags", "golden NaN tolerance", "golden",
           ["--config", config, "--checkpoint", checkpoint, "--tolerance", "nan", "--stream-frames", "1"],
           "expected a number in 0..1")
    s.case("flags", "golden with nothing to check", "golden", ["--config", config, "--checkpoint", checkpoint],
           "nothing to do")

    # Media: a corrupt video is the demo's one error line, nothing from OpenCV before it.
    with open(s.path("corrupt.mp4"), "wb") as f:
        f.write(os.urandom(3000))
    s.case("media", "corrupt video", "demo", ["--video", s.path("corrupt.mp4")], "OpenCV cannot open",
           one_line=True)
    s.case("media", "3-frame clip with --overlay", "demo",
           ["--frames", "3", "--overlay", s.path("overlay3")], "frame_002.png", outcome="ok")
    s.case("media", "render to an unknown extension", "render", [s.path("image.xyz")], "cannot write")

    # --help answers on every tool, exit 0.
    for tool in sorted(tools):
        s.case("--help", tool, tool, ["--help"], "sqhoi", outcome="ok")

    return s.report()


if __name__ == "__main__":
    sys.exit(main())
