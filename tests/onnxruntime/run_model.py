#!/usr/bin/env python3
"""Runs a world-model ONNX file in onnxruntime (PyPI) on inputs saved as .npy files.

usage: run_model.py MODEL.onnx DIR [--time REPEATS]

DIR holds object_K.npy ([1, G] f4) and vertices_K.npy ([1, N, D] f4) for K = 0, 1, ...; the
outputs are written as future_K.npy. With --time, prints one JSON line with the median time of
one run per input (microseconds), single-threaded.
"""
import json
import pathlib
import sys
import time

import numpy as np
import onnxruntime as ort


def main() -> int:
    model, folder = sys.argv[1], pathlib.Path(sys.argv[2])
    repeats = int(sys.argv[4]) if len(sys.argv) > 4 and sys.argv[3] == "--time" else 0
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    session = ort.InferenceSession(model, options, providers=["CPUExecutionProvider"])
    timings = {}
    k = 0
    while (folder / f"object_{k}.npy").exists():
        feeds = {
            "object": np.load(folder / f"object_{k}.npy"),
            "vertices": np.load(folder / f"vertices_{k}.npy"),
        }
        (future,) = session.run(["future"], feeds)
        np.save(folder / f"future_{k}.npy", future.astype(np.float32))
        if repeats:
            samples = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                session.run(["future"], feeds)
                samples.append(time.perf_counter() - t0)
            timings[str(feeds["vertices"].shape[1])] = 1e6 * float(np.median(samples))
        k += 1
    if repeats:
        print(json.dumps({"onnxruntime": ort.__version__, "median_us_by_n": timings}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
