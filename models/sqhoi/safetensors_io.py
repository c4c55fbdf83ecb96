"""safetensors writer and reader (the format of https://github.com/huggingface/safetensors, written
directly: 8-byte little-endian header length, JSON header, raw little-endian data)."""
import json
import struct

import numpy as np

DTYPES = {"F32": np.dtype("<f4"), "F16": np.dtype("<f2"), "I32": np.dtype("<i4"), "U8": np.dtype("u1"),
          "I64": np.dtype("<i8")}
NAMES = {v: k for k, v in DTYPES.items()}


def to_numpy(value):
    if hasattr(value, "detach"):
        value = value.detach().cpu().numpy()
    arr = np.asarray(value)
    dt = arr.dtype.newbyteorder("<") if arr.dtype.itemsize > 1 else arr.dtype
    if dt not in NAMES:
        raise ValueError(f"safetensors: unsupported dtype {arr.dtype}")
    return arr.astype(dt, order="C", copy=False)  # (ascontiguousarray would turn 0-d into 1-d)


def encode(tensors):
    """bytes of a safetensors file; tensors sorted by name, data packed in that order."""
    arrays = {name: to_numpy(t) for name, t in tensors.items()}
    header, offset = {}, 0
    for name in sorted(arrays):
        a = arrays[name]
        header[name] = {"dtype": NAMES[a.dtype], "shape": list(a.shape), "data_offsets": [offset, offset + a.nbytes]}
        offset += a.nbytes
    text = json.dumps(header, sort_keys=True, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)  # pad with spaces so the data starts 8-byte aligned
    return b"".join([struct.pack("<Q", len(text)), text] + [arrays[n].tobytes() for n in sorted(arrays)])


def write(path, tensors):
    with open(path, "wb") as f:
        f.write(encode(tensors))


def decode(blob):
    if len(blob) < 8:
        raise ValueError("safetensors: file shorter than the 8-byte header length")
    (n,) = struct.unpack("<Q", blob[:8])
    if 8 + n > len(blob):
        raise ValueError(f"safetensors: header length {n} exceeds file size {len(blob)}")
    header = json.loads(blob[8:8 + n].decode())
    out = {}
    for name, info in header.items():
        if name == "__metadata__":
            continue
        dt = DTYPES[info["dtype"]]
        begin, end = info["data_offsets"]
        count = int(np.prod(info["shape"], dtype=np.int64))
        if end - begin != count * dt.itemsize or 8 + n + end > len(blob):
            raise ValueError(f"safetensors: tensor '{name}' has bad data_offsets {begin}..{end}")
        out[name] = np.frombuffer(blob, dtype=dt, count=count, offset=8 + n + begin).reshape(tuple(info["shape"]))
    return out


def read(path):
    with open(path, "rb") as f:
        return decode(f.read())
