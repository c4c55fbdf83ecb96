"""Peers of sqhoi on the paper config, single thread: PyTorch 1.13 (int8 ResNet-18 backbone with the onednn
and qnnpack engines, fp32 channels_last, temporal modules fp32 and with dynamic int8 Linears) and OpenCV DNN
4.6 (fp32 ResNet-18 from an ONNX export, int8 through cv2.dnn Net.quantize). The models are the project's
PyTorch model (models/sqhoi) with the shapes of models/configs/paper.json; weights are random (timing does
not depend on them). Prints and writes JSON: {name: {"ms_median", "ms_min", "cpu_ms_median", "runs", ...} or
{"error"}} (wall ms, and process CPU ms).

    /usr/bin/python3 tools/bench/peers/python_peers.py --out build/peers/python.json
"""
import argparse
import copy
import json
import os
import statistics
import sys
import tempfile
import time
import traceback

os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np  # noqa: E402
import torch  # noqa: E402
from torch import nn  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, "models"))
from sqhoi.config import load_config  # noqa: E402
from sqhoi.model import SQHOI  # noqa: E402

torch.set_num_threads(1)
torch.manual_seed(1)


def timed(fn, runs, warmup=3):
    """Wall and process-CPU ms per run (single thread: CPU time is what a shared machine cannot inflate)."""
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        cpu.append((time.process_time() - c0) * 1e3)
        wall.append((time.perf_counter() - t0) * 1e3)
    return {"ms_median": statistics.median(wall), "ms_min": min(wall), "cpu_ms_median": statistics.median(cpu),
            "runs": runs}


class Trunk(nn.Module):
    """The ResNet-18 convolution trunk (conv1 .. layer4); the global mean runs in float outside."""

    def __init__(self, backbone):
        super().__init__()
        self.b = backbone

    def forward(self, x):
        b = self.b
        x = b.maxpool(b.relu(b.bn1(b.conv1(x))))
        return b.layer4(b.layer3(b.layer2(b.layer1(x))))


class Backbone(nn.Module):
    """Trunk + global mean: [1, 3, H, W] -> [1, 512], what sqhoi's push_frame computes."""

    def __init__(self, trunk):
        super().__init__()
        self.trunk = trunk

    def forward(self, x):
        y = self.trunk(x)
        if y.is_quantized:
            y = y.dequantize()
        return y.mean((2, 3))


def int8_backbone(model, engine, image):
    from torch.ao.quantization import get_default_qconfig_mapping
    from torch.ao.quantization.quantize_fx import convert_fx, prepare_fx
    torch.backends.quantized.engine = engine
    trunk = Trunk(copy.deepcopy(model.backbone)).eval()  # FX fusion must not touch the float model
    prepared = prepare_fx(trunk, get_default_qconfig_mapping(engine), (image,))
    with torch.no_grad():
        for _ in range(2):
            prepared(torch.randn_like(image))
    return Backbone(convert_fx(prepared)).eval()


def randomize_batchnorm(model):
    """Distinct BatchNorm statistics per layer, as in a trained network (with the defaults every folded bias is
    equal, and the ONNX exporter shares them through Identity nodes OpenCV 4.6 cannot import)."""
    g = torch.Generator().manual_seed(2)
    for m in model.modules():
        if isinstance(m, nn.BatchNorm2d):
            n = m.num_features
            m.weight.data = 0.5 + torch.rand(n, generator=g)
            m.bias.data = 0.1 * torch.randn(n, generator=g)
            m.running_mean = 0.1 * torch.randn(n, generator=g)
            m.running_var = 0.5 + torch.rand(n, generator=g)


def run_torch(cfg, runs, results):
    model = SQHOI(cfg).eval()
    randomize_batchnorm(model)
    size = cfg["image_size"]
    image = torch.randn(1, 3, size, size)

    def measure(name, fn, **extra):
        try:
            with torch.inference_mode():
                results[name] = dict(timed(fn, runs), **extra)
        except Exception as e:  # one peer failing must not lose the others
            traceback.print_exc()
            results[name] = {"error": f"{type(e).__name__}: {e}"}
        print(f"  {name}: {results[name]}", file=sys.stderr, flush=True)

    for engine in ("onednn", "qnnpack"):
        try:
            q = int8_backbone(model, engine, image)
            torch.backends.quantized.engine = engine
            measure(f"torch_int8_{engine}_backbone", lambda: q(image), engine=engine)
        except Exception as e:
            traceback.print_exc()
            results[f"torch_int8_{engine}_backbone"] = {"error": f"{type(e).__name__}: {e}"}

    fp32 = Backbone(Trunk(model.backbone)).eval().to(memory_format=torch.channels_last)
    image_cl = image.contiguous(memory_format=torch.channels_last)
    measure("torch_fp32_channels_last_backbone", lambda: fp32(image_cl))

    # Temporal modules: encoder/decoders/heads (and hand FK) on a full clip of T backbone features.
    T = cfg["frames"]
    features = torch.randn(1, T, cfg["backbone_widths"][3])
    valid = torch.tensor([T])
    measure("torch_fp32_temporal", lambda: model.temporal(features, valid))
    torch.backends.quantized.engine = "onednn"
    dyn = torch.ao.quantization.quantize_dynamic(copy.deepcopy(model), {nn.Linear}, dtype=torch.qint8)
    measure("torch_dynamic_int8_temporal", lambda: dyn.temporal(features, valid), engine="onednn")
    return Backbone(Trunk(model.backbone)).eval(), image


def run_opencv(fp32_model, image, runs, results):
    try:
        import cv2
    except ImportError as e:
        results["opencv_fp32_backbone"] = results["opencv_int8_backbone"] = {"error": f"no cv2: {e}"}
        return
    cv2.setNumThreads(1)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "resnet18.onnx")
        torch.onnx.export(fp32_model, (image,), path, opset_version=13, input_names=["image"],
                          output_names=["features"])
        blob = image.numpy()
        for name, quantize in (("opencv_fp32_backbone", False), ("opencv_int8_backbone", True)):
            try:
                net = cv2.dnn.readNetFromONNX(path)
                net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
                net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
                if quantize:  # OpenCV's own post-training int8 (per-channel weights), calibrated on a batch of 2 images
                    calib = [np.random.randn(2, *blob.shape[1:]).astype(np.float32)]  # one blob per net input
                    net = net.quantize(calib, cv2.CV_32F, cv2.CV_32F)
                    net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)

                def forward(net=net):
                    net.setInput(blob)
                    return net.forward()
                results[name] = dict(timed(forward, runs), version=cv2.__version__)
            except Exception as e:
                traceback.print_exc()
                results[name] = {"error": f"{type(e).__name__}: {e}"}
            print(f"  {name}: {results[name]}", file=sys.stderr, flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default=os.path.join(ROOT, "models", "configs", "paper.json"))
    ap.add_argument("--runs", type=int, default=10, help="timed runs per peer (after 3 warm-up runs)")
    ap.add_argument("--out", help="write the JSON here too")
    args = ap.parse_args()
    if args.runs < 1:
        ap.error("--runs must be >= 1")
    cfg = load_config(args.config)
    results = {"torch_version": torch.__version__, "threads": torch.get_num_threads(),
               "blas": os.environ.get("SQHOI_PEERS_BLAS", "system libblas.so.3")}
    fp32_model, image = run_torch(cfg, args.runs, results)
    run_opencv(fp32_model, image, args.runs, results)
    text = json.dumps(results, indent=2)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
