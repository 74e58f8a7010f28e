#!/usr/bin/env python3
"""Frequency-response speed: sdt against python-control (Slycot path).

Builds one seeded model (default: 44 states, 8 inputs, 6 outputs, lightly
damped structural modes in a random basis), times python-control's
`frequency_response` over N frequencies (per-point setup included, as the
library does it), then runs the sdt timing example on the same model and
frequencies, checks that both responses agree, and prints the ratio.

Setup (once):  python3 -m venv .venv && . .venv/bin/activate &&
               pip install control slycot numpy
Run:           python3 scripts/python_control_compare.py [--states 44]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import control


def structural_model(nx, nu, ny, seed):
    """Modal pairs w_j in [1, 100] rad/s, damping 0.5 %, in a random
    orthonormal basis (well conditioned, so both responses can be compared
    to near machine precision)."""
    rng = np.random.default_rng(seed)
    a = np.zeros((nx, nx))
    for k, w in enumerate(np.geomspace(1.0, 100.0, nx // 2)):
        i = 2 * k
        a[i, i + 1] = 1.0
        a[i + 1, i] = -w * w
        a[i + 1, i + 1] = -2 * 0.005 * w
    q, _ = np.linalg.qr(rng.standard_normal((nx, nx)))
    a = q @ a @ q.T
    b = rng.standard_normal((nx, nu))
    c = rng.standard_normal((ny, nx))
    d = rng.standard_normal((ny, nu))
    return a, b, c, d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--states", type=int, default=44)
    ap.add_argument("--inputs", type=int, default=8)
    ap.add_argument("--outputs", type=int, default=6)
    ap.add_argument("--frequencies", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    a, b, c, d = structural_model(args.states, args.inputs, args.outputs, args.seed)
    w = np.geomspace(0.1, 1000.0, args.frequencies)
    sys_ = control.ss(a, b, c, d)

    best = float("inf")
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        resp = control.frequency_response(sys_, w)
        best = min(best, time.perf_counter() - t0)
    g = np.asarray(resp.complex)  # [output][input][k]
    py_us = best / len(w) * 1e6
    print(f"python-control {control.__version__} (slycot): {py_us:.2f} us per frequency "
          f"({args.states} states, {args.inputs} inputs, {args.outputs} outputs, {len(w)} frequencies)")

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as tmp:
        model = os.path.join(tmp, "model.json")
        with open(model, "w") as f:
            json.dump({"a": a.tolist(), "b": b.tolist(), "c": c.tolist(), "d": d.tolist(),
                       "w": w.tolist(), "repeat": args.repeat}, f)
        out = subprocess.run(["cargo", "run", "--quiet", "--release", "--example", "freqresp_timing", "--", model],
                             cwd=root, check=True, capture_output=True, text=True).stdout
    result = json.loads(out)
    g_sdt = np.array(result["re"]) + 1j * np.array(result["im"])  # [k][output][input]
    err = np.max(np.abs(g_sdt - np.moveaxis(g, 2, 0))) / np.max(np.abs(g))
    for name, us in result["us_per_frequency"].items():
        print(f"sdt {name}: {us:.2f} us per frequency  ({py_us / us:.1f}x faster than python-control)")
    print(f"max |G_sdt - G_python| / max |G| = {err:.2e}")
    if err > 1e-9:
        sys.exit("responses disagree")


if __name__ == "__main__":
    main()
