import json
import struct
import unittest

import numpy as np

import support  # noqa: F401
from sqhoi import safetensors_io as st


class SafetensorsTest(unittest.TestCase):
    def tensors(self):
        rng = np.random.default_rng(0)
        return {"b.weight": rng.standard_normal((3, 5)).astype(np.float32),
                "a.clip": rng.integers(0, 256, (2, 4, 4, 3)).astype(np.uint8),
                "c.valid": np.array([7], dtype=np.int32),
                "h.half": rng.standard_normal((2, 3)).astype(np.float16),
                "scalar": np.array(1.5, dtype=np.float32),
                "empty": np.zeros((0, 4), dtype=np.float32)}

    def test_round_trip_keeps_dtype_shape_and_bits(self):
        src = self.tensors()
        back = st.decode(st.encode(src))
        self.assertEqual(sorted(back), sorted(src))
        for name, a in src.items():
            self.assertEqual(back[name].dtype, a.dtype, name)
            self.assertEqual(back[name].shape, a.shape, name)
            self.assertEqual(back[name].tobytes(), a.tobytes(), name)

    def test_header_is_aligned_space_padded_and_sorted(self):
        blob = st.encode(self.tensors())
        (n,) = struct.unpack("<Q", blob[:8])
        self.assertEqual((8 + n) % 8, 0)
        text = blob[8:8 + n].decode()
        self.assertEqual(text, text.rstrip(" ") + " " * (len(text) - len(text.rstrip(" "))))
        header = json.loads(text)
        names = list(header)
        self.assertEqual(names, sorted(names))
        end = 0
        for name in names:  # data packed contiguously in name order
            begin, stop = header[name]["data_offsets"]
            self.assertEqual(begin, end, name)
            end = stop
        self.assertEqual(8 + n + end, len(blob))
        self.assertEqual(header["b.weight"], {"dtype": "F32", "shape": [3, 5], "data_offsets": [
            header["b.weight"]["data_offsets"][0], header["b.weight"]["data_offsets"][0] + 60]})

    def test_data_is_little_endian(self):
        blob = st.encode({"x": np.array([1.0], dtype=">f4"), "y": np.array([258], dtype=np.int32)})
        self.assertEqual(blob[-8:], struct.pack("<f", 1.0) + struct.pack("<i", 258))

    def test_encoding_is_deterministic_whatever_the_insertion_order(self):
        src = self.tensors()
        self.assertEqual(st.encode(src), st.encode(dict(reversed(list(src.items())))))

    def test_truncated_file_is_rejected(self):
        blob = st.encode(self.tensors())
        with self.assertRaisesRegex(ValueError, "bad data_offsets"):
            st.decode(blob[:-1])
        with self.assertRaisesRegex(ValueError, "header length"):
            st.decode(blob[:20])


if __name__ == "__main__":
    unittest.main()
