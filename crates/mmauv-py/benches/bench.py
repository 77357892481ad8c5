#!/usr/bin/env python3
"""Times the Python module against the Rust library, a plain-Python loop and numba, in one
sitting (BENCHMARKS.md, "Python module").

    python3 crates/mmauv-py/benches/bench.py [--reps 15]

Needs the module installed (pip install ./crates/mmauv-py); numba (for benches/peers/numba_loop.py)
is optional. Each repetition runs every case once, in turn, so that the machine's load falls
on all of them alike; the table gives the minimum and the median over the repetitions.

- ``mmauv.run("paper-nominal")`` end to end from Python (load the preset, simulate 10,000 steps
  recording every column and the metrics, hand the columns to numpy, the summary as a dict),
  against the same work in Rust alone, in the same binary (``_bench_library``, GIL released),
  and against the simulation with no recording at all.
- one ``Simulation.step`` from Python: with the built-in controller (``sim.step()``), with a
  Python controller that asks the built-in one and passes its command (``controller_command()``
  then ``step(thrust, w1c)``), and with the state and reference read as dicts each step.
- the same closed loop (paper dive, backstepping, RK4, h = 0.1 s) per step in plain Python
  (``validation/independent.py``'s functions, without its CSV), in numba for a whole run
  (``benches/peers/numba_loop.py``'s ``simulate``), and numba's step and controller called
  from a Python loop, which is what a numba user stepping from Python pays.
"""

import argparse
import importlib.util
import math
import os
import pathlib
import platform
import statistics
import sys
import time
import tomllib

import mmauv
from mmauv import _mmauv

REPO = pathlib.Path(__file__).resolve().parents[3]
STEPS = 10_000
PRESET = "paper-nominal"


def load_module(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def resolved(**set_):
    return tomllib.loads(mmauv.check(PRESET, set=set_ or None)["scenario"])


# --- cases: each returns seconds for one unit (a run, or one step) -------------------------


def case_library_record():
    return _mmauv._bench_library(PRESET, 1, True)[0]


def case_library_bare():
    return _mmauv._bench_library(PRESET, 1, False)[0]


def case_run():
    t0 = time.perf_counter()
    mmauv.run(PRESET)
    return time.perf_counter() - t0


SHORT = {"simulation.duration": 0.1, "simulation.settle_time": 0.0}


def case_library_short():
    return _mmauv._bench_library(PRESET, 1, True, [f"{k}={v}" for k, v in SHORT.items()])[0]


def case_run_short():
    t0 = time.perf_counter()
    mmauv.run(PRESET, set=SHORT)
    return time.perf_counter() - t0


def case_step_builtin():
    sim = mmauv.Simulation(PRESET)
    step = sim.step
    t0 = time.perf_counter()
    for _ in range(STEPS + 1):
        step()
    return (time.perf_counter() - t0) / (STEPS + 1)


def case_step_python_controller():
    sim = mmauv.Simulation(PRESET)
    t0 = time.perf_counter()
    for _ in range(STEPS + 1):
        c = sim.controller_command()
        sim.step(c["thrust"], c["w1c"])
    return (time.perf_counter() - t0) / (STEPS + 1)


def case_step_reading_state():
    sim = mmauv.Simulation(PRESET)
    t0 = time.perf_counter()
    for _ in range(STEPS + 1):
        st = sim.state
        ref = sim.reference
        sim.step()
    assert st and ref
    return (time.perf_counter() - t0) / (STEPS + 1)


def make_plain_python():
    ind = load_module("independent", REPO / "validation" / "independent.py")
    sc = resolved(**{"moving_mass.end_stops": False})
    p = ind.params_from_scenario(sc)
    ctl = sc["controller"]
    pc = ind.controller_params(p, ctl.get("model_error", {}))
    gains = {k: float(ctl[k]) for k in ("k_e", "k_z", "k_s", "k_d", "k_p", "k_w", "a_min")}
    gains["delta"] = (float(ctl["delta"][0]), float(ctl["delta"][1]))
    gains["servo"] = "paper"
    gains["surge_interaction"] = "servo"
    limits = {"f_min": float(sc["thruster"]["f_min"]), "f_max": float(sc["thruster"]["f_max"])}
    ref = ind.make_reference(sc["trajectory"])
    tau_d = ind.make_disturbance(sc.get("disturbance", {}))
    h = float(sc["simulation"]["step"])
    ini = sc["initial"]
    X0 = [float(ini[k]) for k in ("x", "y", "theta", "u", "v", "r", "s", "s_dot", "w1")]

    def case():
        X = X0
        t0 = time.perf_counter()
        for k in range(STEPS):
            t = k * h
            out = ind.backstepping(pc, gains, limits, X, ref(t))
            F, w1c = out["F"], out["w1c"]

            def f(tt, XX, F=F, w1c=w1c):
                return ind.plant_rhs(p, XX, F, w1c, tau_d(tt))

            X = ind.rk4_step(f, t, X, h)
        return (time.perf_counter() - t0) / STEPS

    return case


def make_numba():
    try:
        import numba  # noqa: F401
        import numpy as np
    except ImportError as e:
        return None, None, f"numba not importable: {e}"
    nl = load_module("numba_loop", REPO / "benches" / "peers" / "numba_loop.py")
    sc = resolved()
    P, C, G, R, D, S, X0, _ = nl.setup(sc)
    out = np.empty(nl.N_METRICS)
    rec = np.empty((0, len(nl.RECORD)))
    nl.simulate(P, C, G, R, D, S, X0, out, rec)  # JIT warm-up
    h, stops, restitution, don = S[0], S[7] != 0.0, S[8], S[9] != 0.0
    f_min, f_max = S[5], S[6]
    paper_dive, backstepping, plant_step = nl.paper_dive, nl.backstepping, nl.plant_step
    ref0 = paper_dive(R, 0.0)
    backstepping(C, G, X0, ref0)
    plant_step(P, X0, nl.FREE, 1.0, 0.0, D, don, 0.0, h, stops, restitution)

    def whole_run():
        t0 = time.perf_counter()
        nl.simulate(P, C, G, R, D, S, X0, out, rec)
        return (time.perf_counter() - t0) / STEPS

    def stepped_from_python():
        X, contact = X0, nl.FREE
        t0 = time.perf_counter()
        for k in range(STEPS):
            t = k * h
            ref = paper_dive(R, t)
            f_raw, w1c = backstepping(C, G, X, ref)[:2]
            F = min(max(f_raw, f_min), f_max)
            X, contact, _, _ = plant_step(P, X, contact, F, w1c, D, don, t, h, stops, restitution)
        return (time.perf_counter() - t0) / STEPS

    return whole_run, stepped_from_python, ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=15)
    args = ap.parse_args()
    plain = make_plain_python()
    numba_run, numba_stepped, numba_missing = make_numba()
    cases = [
        ("Rust library: load + 1000 s run recording every column and the metrics", case_library_record, "ms"),
        ("Rust library: load + 1000 s run, no recording", case_library_bare, "ms"),
        ("mmauv.run(\"paper-nominal\") from Python", case_run, "ms"),
        ("Rust library: the same, 0.1 s run (2 samples): the fixed costs", case_library_short, "us"),
        ("mmauv.run of the 0.1 s run from Python", case_run_short, "us"),
        ("Simulation.step() (built-in controller)", case_step_builtin, "us"),
        ("controller_command() + step(thrust, w1c)", case_step_python_controller, "us"),
        ("state + reference read + step()", case_step_reading_state, "us"),
        ("plain Python (validation/independent.py), per step", plain, "us"),
    ]
    if numba_run:
        cases += [
            ("numba, whole run in @njit, per step", numba_run, "us"),
            ("numba step + controller called from a Python loop, per step", numba_stepped, "us"),
        ]
    for _, f, _ in cases:  # warm-up
        f()
    times = {name: [] for name, _, _ in cases}
    for r in range(args.reps):
        print(f"repetition {r + 1}/{args.reps}", file=sys.stderr, flush=True)
        for name, f, _ in cases:
            times[name].append(f())
    scale = {"ms": 1e3, "us": 1e6}
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"Python {platform.python_version()}, mmauv {mmauv.__version__}, reps {args.reps}")
    if numba_missing:
        print(f"({numba_missing})")
    print()
    print("| case | min | median |")
    print("|---|---|---|")
    for name, _, unit in cases:
        t = times[name]
        s = scale[unit]
        print(f"| {name} | {min(t) * s:.3g} {unit} | {statistics.median(t) * s:.3g} {unit} |")
    lib, run = min(times[cases[0][0]]), min(times[cases[2][0]])
    print(f"\nmmauv.run over the Rust library, 1000 s run: {(run - lib) * 1e3:+.3g} ms ({run / lib:.2f}x)")
    lib, run = min(times[cases[3][0]]), min(times[cases[4][0]])
    print(f"mmauv.run over the Rust library, 0.1 s run: {(run - lib) * 1e6:+.3g} us ({run / lib:.2f}x)")


if __name__ == "__main__":
    main()
