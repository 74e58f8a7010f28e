#!/usr/bin/env python3
"""sdt's generated Rust and generated C against python-control and numpy.

By default on the bundled 44-state model `sc_ten_mode_arrays` (8 inputs,
6 outputs), at a few parameter points (the first one theta = 0.7 rad,
m_hub = 950 kg; then the nominal and seeded random points in the ranges);
`--dense SEED` adds (or, with `--dense-only`, takes only) the random
44-state spacecraft with dense modal couplings of sdt-bench's
`dense_spacecraft` (full random participation factors, positive residual
mass).

1. Frequency response over N log-spaced frequencies (default 1000 in
   [1e-2, 1e3] rad/s). A, B, C, D at the point come from
   `sdt eval MODEL --set ... --json`; python-control's
   `frequency_response` (Slycot path, its per-call setup included) is timed
   on them, best of several repeats. sdt-bench's timing program
   `freq_timing` times, on the same point and frequencies, the generated
   Rust's `freq_response_many` and the generated C's `NAME_freqresp_many`
   (built by `cc` with -O2 and with -O2 -march=native), each of which
   evaluates the model at the point first (the whole per-point cost). The
   responses must agree (max |G1 - G2| / max |G| <= 1e-8, python-control
   against each, each C against the Rust, or the script fails).
2. Parameter-point evaluation. The LFT data come from `sdt lft MODEL
   --json`: the constant matrix M (rows [xd; y; z], columns [x; u; w]),
   the blocks (parameter, occurrences, LFT variable centre and
   half-width; an angle's LFT variable is tan(theta / 4)) and the
   partition sizes. numpy evaluates the upper LFT the straightforward way,
   Delta = diag(delta_i I_ri) dense, delta_i = (v(p_i) - centre_i) / half_width_i,
   [A B; C D] = M11 + M12 Delta (I - M22 Delta)^-1 M21, timed per point
   (best of many repeats), against the generated Rust `eval_into` and C
   `NAME_eval` at the same point; they must agree to 1e-10 relative
   (Frobenius norm per matrix).

`--model NAME` picks another bundled model among those whose generated Rust
the timing program includes (sc_ten_mode_arrays, sc_two_arrays,
wheel_platform). `--random` keeps the earlier mode: a seeded random
structural model (`--states`, `--inputs`, `--outputs`) timed with
python-control and the sdt runtime only (`examples/freqresp_timing.rs`).

Setup (once):  python3 -m venv .venv && . .venv/bin/activate &&
               pip install control slycot numpy
Run:           python3 scripts/python_control_compare.py [--model NAME] [--point theta=0.7,m_hub=950 ...]
               python3 scripts/python_control_compare.py --points 1 --dense 1 --dense 2
               python3 scripts/python_control_compare.py --random [--states 44]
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

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TIMED_MODELS = ("sc_ten_mode_arrays", "sc_two_arrays", "wheel_platform")
FIRST_POINT = {"theta": 0.7, "m_hub": 950.0}


def cargo_run(args, what, release=True):
    """Output of `cargo run --quiet [--release] ARGS` at the repository root
    (the untimed tools, `sdt` and `dense_spacecraft`, in the debug profile)."""
    proc = subprocess.run(["cargo", "run", "--quiet"] + (["--release"] if release else []) + args,
                          cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"{what} failed:\n{proc.stderr}")
    return proc.stdout


def sdt_json(*args):
    return json.loads(cargo_run(["-p", "sdt-cli", "--bin", "sdt", "--"] + list(args) + ["--json"],
                                "sdt " + " ".join(args), release=False))


def timing(request):
    """Runs examples/freqresp_timing.rs on a request; its JSON answer."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "request.json")
        with open(path, "w") as f:
            json.dump(request, f)
        return json.loads(cargo_run(["--example", "freqresp_timing", "--", path], "timing example"))


def best_time(f, repeat, number=1):
    """Best time (s) of one call of f over `repeat` batches of `number` calls."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def python_control_response(a, b, c, d, w, repeat):
    """python-control's frequency response, indexed [k][output][input], and
    the best time per call (s)."""
    sys_ = control.ss(a, b, c, d)
    box = {}

    def run():
        box["resp"] = control.frequency_response(sys_, w)

    t = best_time(run, repeat)
    return np.moveaxis(np.asarray(box["resp"].complex), 2, 0), t


def rel_max(g, ref):
    return np.max(np.abs(g - ref)) / np.max(np.abs(ref))


# ---------------------------------------------------------------- random model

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


def random_mode(args):
    a, b, c, d = structural_model(args.states, args.inputs, args.outputs, args.seed)
    w = np.geomspace(0.1, 1000.0, args.frequencies)
    g, t = python_control_response(a, b, c, d, w, args.repeat)
    py_us = t / len(w) * 1e6
    print(f"python-control {control.__version__} (slycot): {py_us:.2f} us per frequency "
          f"({args.states} states, {args.inputs} inputs, {args.outputs} outputs, {len(w)} frequencies)")
    result = timing({"a": a.tolist(), "b": b.tolist(), "c": c.tolist(), "d": d.tolist(),
                     "w": w.tolist(), "repeat": args.repeat})
    g_sdt = np.array(result["re"]) + 1j * np.array(result["im"])
    err = rel_max(g_sdt, g)
    for name, us in result["us_per_frequency"].items():
        print(f"sdt {name}: {us:.2f} us per frequency  ({py_us / us:.1f}x faster than python-control)")
    print(f"max |G_sdt - G_python| / max |G| = {err:.2e}")
    if err > 1e-9:
        sys.exit("responses disagree")


# ---------------------------------------------------------------- bundled model

class UpperLft:
    """The LFT of `sdt lft --json`, evaluated densely with numpy."""

    def __init__(self, data, params):
        self.m = np.array(data["m"])
        self.nx, self.nu, self.ny, self.nz = (data[k] for k in ("nx", "nu", "ny", "nz"))
        self.blocks = data["blocks"]
        declared = {p["name"] for p in params}
        for blk in self.blocks:
            assert blk["name"] in declared, blk["name"]
        n, m = self.nx + self.ny, self.nx + self.nu
        self.m11 = self.m[:n, :m]
        self.m12 = self.m[:n, m:]
        self.m21 = self.m[n:, :m]
        self.m22 = self.m[n:, m:]

    def deltas(self, values):
        """Normalised value of each block: the LFT variable (the value, or
        tan(theta / 4) for an angle) minus the centre, over the half-width."""
        out = []
        for blk in self.blocks:
            v = values[blk["name"]]
            var = np.tan(v / 4.0) if blk["angle"] else v
            out.append((var - blk["center"]) / blk["half_width"])
        return out

    def eval(self, values):
        """A, B, C, D at physical values (a dict name -> value)."""
        delta = np.diag(np.repeat(self.deltas(values), [b["occurrences"] for b in self.blocks]))
        x = np.linalg.solve(np.eye(self.nz) - self.m22 @ delta, self.m21)
        abcd = self.m11 + self.m12 @ delta @ x
        nx = self.nx
        return abcd[:nx, :nx], abcd[:nx, nx:], abcd[nx:, :nx], abcd[nx:, nx:]


def parse_point(text):
    out = {}
    for item in text.split(","):
        name, _, value = item.partition("=")
        out[name.strip()] = float(value)
    return out


def default_points(params, count, seed):
    """theta = 0.7, m_hub = 950 where the model has them, the nominal, then
    seeded random points uniform in the ranges."""
    nominal = {p["name"]: p["nominal"] for p in params}
    first = dict(nominal, **{k: v for k, v in FIRST_POINT.items() if k in nominal})
    points = [first] if first != nominal else []
    points.append(nominal)
    rng = np.random.default_rng(seed)
    while len(points) < count:
        points.append({p["name"]: float(rng.uniform(p["lo"], p["hi"])) for p in params})
    return points[:count]


def freq_timing(request):
    """Runs sdt-bench's `freq_timing` (generated Rust and generated C, the C
    compiled with -O2 and with -O2 -march=native) on a request; its JSON answer."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "request.json")
        with open(path, "w") as f:
            json.dump(request, f)
        return json.loads(cargo_run(["-p", "sdt-bench", "--features", "dense", "--bin", "freq_timing",
                                     "--", path], "freq_timing"))


C_FLAGS = ("C -O2", "C -O2 -march=native")


def model_mode(args):
    """The bundled model (`--model`) and the dense spacecraft (`--dense SEED`)."""
    runs = [] if args.dense_only else [("model", args.model)]
    runs += [("dense", seed) for seed in (args.dense or [])]
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for kind, which in runs:
            failures += one_model(args, kind, which, tmp)
    if failures:
        sys.exit("\n".join(failures))


def one_model(args, kind, which, tmp):
    if kind == "model":
        if which not in TIMED_MODELS:
            sys.exit(f"--model: the timing program has generated code for {', '.join(TIMED_MODELS)} only")
        path = os.path.join(ROOT, "examples", "models", which + ".toml")
        request = {"model": which}
        title = which
    else:
        path = os.path.join(tmp, f"dense_spacecraft_{which}.toml")
        with open(path, "w") as f:
            f.write(cargo_run(["-p", "sdt-bench", "--bin", "dense_spacecraft", "--", str(which)],
                              "dense_spacecraft", release=False))
        request = {"dense": which}
        title = f"dense_spacecraft_{which} (random full participation factors)"
    info = sdt_json("info", path)
    params = info["params"]
    names = [p["name"] for p in params]
    if args.point:
        points = []
        for text in args.point:
            given = parse_point(text)
            unknown = set(given) - set(names)
            if unknown:
                sys.exit(f"--point: unknown parameters {sorted(unknown)} (parameters: {names})")
            points.append({p["name"]: given.get(p["name"], p["nominal"]) for p in params})
    else:
        points = default_points(params, args.points, args.seed)
    w = np.geomspace(1e-2, 1e3, args.frequencies)
    print(f"{title}: {info['states']} states, {len(info['inputs'])} inputs, "
          f"{len(info['outputs'])} outputs, delta size {info['delta_size']}; "
          f"{len(w)} frequencies in [1e-2, 1e3] rad/s; python-control {control.__version__} (slycot), "
          f"numpy {np.__version__}")

    lft = UpperLft(sdt_json("lft", path), params)
    request.update({"points": [[pt[n] for n in names] for pt in points], "w": w.tolist(),
                    "repeat": args.repeat, "eval_repeat": args.eval_repeat})
    result = freq_timing(request)
    assert result["params"] == names

    worst_fr, worst_eval, failures = 0.0, 0.0, []
    rows = []
    for pt, res in zip(points, result["points"]):
        label = ", ".join(f"{n} = {pt[n]:.6g}" for n in names)
        sets = [x for n in names for x in ("--set", f"{n}={pt[n]!r}")]
        ev = sdt_json("eval", path, *sets)
        a, b, c, d = (np.array(ev[k], dtype=float) for k in "abcd")
        g_py, t_py = python_control_response(a, b, c, d, w, args.repeat)
        responses = {"Rust": res["rust"]}
        responses.update({flag: res["c"][flag] for flag in C_FLAGS})
        g = {name: np.array(r["re"]) + 1j * np.array(r["im"]) for name, r in responses.items()}
        errs = {f"{name} vs python-control": rel_max(gn, g_py) for name, gn in g.items()}
        errs.update({f"{flag} vs Rust": rel_max(g[flag], g["Rust"]) for flag in C_FLAGS})
        worst_fr = max(worst_fr, *errs.values())
        if max(errs.values()) > 1e-8:
            failures.append(f"{title}, {label}: frequency responses disagree: {errs}")
        for name, r in responses.items():
            if r["freqresp_status"] != 0:
                failures.append(f"{title}, {label}: {name} frequency response status {r['freqresp_status']}")

        # numpy's dense upper LFT against the generated evals (Rust and C).
        t_np = best_time(lambda: lft.eval(pt), args.repeat, args.numpy_repeat)
        np_abcd = lft.eval(pt)
        evals = {"Rust": res["abcd"]}
        evals.update({flag: res["c"][flag]["abcd"] for flag in C_FLAGS})
        eval_errs = []
        for name, abcd in evals.items():
            gen = [np.array(abcd[k]) for k in "abcd"]
            errs_m = [np.linalg.norm(x - y) / max(np.linalg.norm(y), np.finfo(float).tiny)
                      for x, y in zip(gen, np_abcd)]
            eval_errs.append(max(errs_m))
            if max(errs_m) > 1e-10:
                failures.append(f"{title}, {label}: numpy F_u and the generated {name} eval disagree: "
                                f"A, B, C, D relative errors {errs_m}")
        worst_eval = max(worst_eval, *eval_errs)

        py_us = t_py / len(w) * 1e6
        fr = [responses[n]["us_per_frequency"] for n in ("Rust",) + C_FLAGS]
        ev_us = [responses[n]["eval_us"] for n in ("Rust",) + C_FLAGS]
        rows.append((label, py_us, fr, t_np * 1e6, ev_us, max(errs.values()), max(eval_errs)))

    print()
    print("Frequency response, us per frequency (best of %d; evaluation at the point and every "
          "per-point setup included):" % args.repeat)
    print(f"  {'point':<34} {'python-control':>14} {'Rust':>8} {'C -O2':>8} {'C native':>8} "
          f"{'pc/Rust':>8} {'pc/C-O2':>8} {'pc/Cnat':>8} {'max rel err':>11}")
    for r in rows:
        print(f"  {r[0]:<34} {r[1]:>14.2f} {r[2][0]:>8.3f} {r[2][1]:>8.3f} {r[2][2]:>8.3f} "
              f"{r[1] / r[2][0]:>7.1f}x {r[1] / r[2][1]:>7.1f}x {r[1] / r[2][2]:>7.1f}x {r[5]:>11.1e}")
    print()
    print("Evaluation at the point (A, B, C, D), us per call:")
    print(f"  {'point':<34} {'numpy F_u':>10} {'Rust':>8} {'C -O2':>8} {'C native':>8} "
          f"{'np/Rust':>8} {'np/C-O2':>8} {'np/Cnat':>8} {'max rel err':>11}")
    for r in rows:
        print(f"  {r[0]:<34} {r[3]:>10.2f} {r[4][0]:>8.3f} {r[4][1]:>8.3f} {r[4][2]:>8.3f} "
              f"{r[3] / r[4][0]:>7.1f}x {r[3] / r[4][1]:>7.1f}x {r[3] / r[4][2]:>7.1f}x {r[6]:>11.1e}")
    print()
    print(f"worst frequency-response disagreement {worst_fr:.2e} (limit 1e-8); "
          f"worst evaluation disagreement {worst_eval:.2e} (limit 1e-10)")
    print()
    return failures


def main():
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Bundled models with generated code in the timing program: " + ", ".join(TIMED_MODELS))
    ap.add_argument("--model", default="sc_ten_mode_arrays",
                    help="bundled model (one of: %s)" % ", ".join(TIMED_MODELS))
    ap.add_argument("--point", action="append",
                    help="parameter point NAME=VALUE,NAME=VALUE (repeatable; others nominal)")
    ap.add_argument("--points", type=int, default=4, help="number of default points")
    ap.add_argument("--dense", type=int, action="append", metavar="SEED",
                    help="also the dense spacecraft of this seed (sdt-bench's dense_spacecraft; "
                         "seeds with generated Rust in freq_timing: 1, 2, 3; repeatable)")
    ap.add_argument("--dense-only", action="store_true",
                    help="with --dense: skip the bundled model")
    ap.add_argument("--random", action="store_true",
                    help="the seeded random structural model instead (python-control and sdt runtime)")
    ap.add_argument("--states", type=int, default=44, help="--random: states")
    ap.add_argument("--inputs", type=int, default=8, help="--random: inputs")
    ap.add_argument("--outputs", type=int, default=6, help="--random: outputs")
    ap.add_argument("--frequencies", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=30, help="repeats (the best is kept)")
    ap.add_argument("--eval-repeat", type=int, default=2000,
                    help="generated eval calls per timed batch")
    ap.add_argument("--numpy-repeat", type=int, default=100,
                    help="numpy F_u calls per timed batch")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    if args.random:
        random_mode(args)
    else:
        model_mode(args)


if __name__ == "__main__":
    main()
