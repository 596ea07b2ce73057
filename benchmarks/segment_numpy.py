#!/usr/bin/env python3
"""The segmentation pipeline of robosched (docs/learning.md) in numpy/scipy, for comparison with
BM_Segment/100000/10 of benchmarks/learning_bench.cpp: cdist (Euclidean), relevance
R = 1 / (1 + D), argmax over frames (ties: lowest index, like numpy's argmax), threshold against
d_max, then W (nearest assigned columns before/after) and the segments.

Run: /usr/bin/python3 benchmarks/segment_numpy.py [n_samples] [n_frames]
Needs numpy and scipy (Debian: apt-get install python3-numpy python3-scipy).
"""
import sys
import time

import numpy as np
from scipy.spatial.distance import cdist


def make_problem(n, m, seed=11):
    rng = np.random.default_rng(seed)
    origins = np.column_stack([rng.uniform(0.3, 0.7, m), rng.uniform(-0.5, 0.5, m), rng.uniform(0.0, 0.3, m)])
    d_max = rng.uniform(0.03, 0.15, m)
    steps = rng.normal(size=(n, 3)) * 0.003
    x = np.empty((n, 3))
    p = np.array([0.5, 0.0, 0.2])
    lo, hi = np.array([0.3, -0.5, 0.0]), np.array([0.7, 0.5, 0.4])
    for j in range(n):  # clamped random walk, as in the C++ benchmark
        p = np.clip(p + steps[j], lo, hi)
        x[j] = p
    return origins, d_max, x


def segment(origins, d_max, x):
    d = cdist(origins, x)  # m x n
    r = 1.0 / (1.0 + d)
    best = np.argmax(r, axis=0)
    cols = np.arange(x.shape[0])
    assigned = d[best, cols] < d_max[best]
    u = np.where(assigned, best, -1)
    # W: nearest assigned column before (forward fill) and after (backward fill).
    idx = np.where(assigned, cols, -1)
    prev = np.maximum.accumulate(idx)
    idx_next = np.where(assigned, cols, x.shape[0])
    nxt = np.minimum.accumulate(idx_next[::-1])[::-1]
    has_prev, has_next = prev >= 0, nxt < x.shape[0]
    p_frame = np.where(has_prev, u[np.clip(prev, 0, None)], -1)
    s_frame = np.where(has_next, u[np.clip(nxt, None, x.shape[0] - 1)], -1)
    pre = np.where(has_prev, p_frame, s_frame)
    sub = np.where(has_next, s_frame, p_frame)
    pre = np.where(assigned, u, pre)
    sub = np.where(assigned, u, sub)
    change = np.flatnonzero((pre[1:] != pre[:-1]) | (sub[1:] != sub[:-1])) + 1
    starts = np.concatenate([[0], change])
    return u, pre, sub, starts


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
    m = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    origins, d_max, x = make_problem(n, m)
    segment(origins, d_max, x)  # warm up
    reps = 20

    def core():
        d = cdist(origins, x)
        r = 1.0 / (1.0 + d)
        best = np.argmax(r, axis=0)
        return d[best, np.arange(n)] < d_max[best]

    def timed(fn):
        # Wall time and CPU time of this process: Google Benchmark's "Time" and "CPU" columns.
        # On a loaded machine compare CPU with CPU.
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(reps):
            fn()
        return (time.perf_counter() - t0) / reps, (time.process_time() - c0) / reps

    full_wall, full_cpu = timed(lambda: segment(origins, d_max, x))
    core_wall, core_cpu = timed(core)
    print(f"numpy/scipy segmentation, {n} samples x {m} frames (wall / CPU per run):")
    print(f"  cdist + relevance + argmax + threshold: {core_wall * 1e3:.2f} ms / {core_cpu * 1e3:.2f} ms")
    print(f"  whole pipeline (incl. W and segments):  {full_wall * 1e3:.2f} ms / {full_cpu * 1e3:.2f} ms")

if __name__ == "__main__":
    main()
