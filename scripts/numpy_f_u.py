#!/usr/bin/env python3
"""numpy's dense upper LFT F_u on the output of `sdt lft MODEL --json`, timed.

For each JSON file given, at theta = 0 and theta = 0.7 rad (m_hub =
1100 kg, the points of `sdt-bench`'s `eval_timing` programs, Rust and C):
Delta = diag(delta_i I_ri) dense, delta_i = (v(p_i) - centre_i) /
half_width_i with v = tan(theta / 4) for an angle, and
[A B; C D] = M11 + M12 Delta (I - M22 Delta)^-1 M21 by `numpy.linalg.solve`,
timed with `timeit`: the minimum over 15 repeats of the mean of 2000 calls
(the machine may be loaded by other work; the minimum is the least
disturbed figure).

    sdt lft examples/models/sc_ten_mode_arrays.toml --json > sc.json
    python3 scripts/numpy_f_u.py sc.json
"""
import json
import math
import sys
import timeit

import numpy as np


def delta(blocks, values):
    """The diagonal of Delta at physical values (SI, rad for angles)."""
    out = []
    for b in blocks:
        v = values[b["name"]]
        if b["angle"]:
            v = math.tan(v / 4.0)
        out += [(v - b["center"]) / b["half_width"]] * b["occurrences"]
    return np.array(out)


def f_u(m, no, nc, d):
    """[A B; C D] of the upper LFT of m closed with Delta = diag(d)."""
    m11, m12, m21, m22 = m[:no, :nc], m[:no, nc:], m[no:, :nc], m[no:, nc:]
    dm = np.diag(d)
    return m11 + m12 @ dm @ np.linalg.solve(np.eye(len(d)) - m22 @ dm, m21)


def main():
    for path in sys.argv[1:]:
        with open(path) as f:
            data = json.load(f)
        m = np.array(data["m"], dtype=float)
        no = data["nx"] + data["ny"]
        nc = data["nx"] + data["nu"]
        for theta in (0.0, 0.7):
            d = delta(data["blocks"], {"theta": theta, "m_hub": 1100.0})
            calls = 2000
            best = min(timeit.repeat(lambda: f_u(m, no, nc, d), number=calls, repeat=15))
            print(f"{path}: theta = {theta}: numpy F_u {best / calls * 1e6:.1f} us")


if __name__ == "__main__":
    main()
