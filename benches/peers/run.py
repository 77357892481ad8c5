#!/usr/bin/env python3
"""Times mmauv against its numba peer (numba_loop.py), side by side in one sitting.

    python3 benches/peers/run.py --mmauv PATH/TO/mmauv --profile-run PATH/TO/profile_run

(`cargo build --release --bin mmauv --example profile_run` builds both: target/release/mmauv
and target/release/examples/profile_run.) Prints a markdown table on stdout, progress on
stderr.

Measured, alternating mmauv and numba in each repetition, minimum over the repetitions:

- ns per closed-loop step (controller + RK4 step, 10,000 steps per 1000 s run) for one run of
  paper-nominal without end stops (the headline), and of paper-nominal with end stops and
  paper-robustness (end stops, 5% model errors, three disturbance sines). mmauv: the wall time
  of `profile_run SCENARIO N` minus that of `profile_run SCENARIO 0` (process start-up and
  loading the scenario), over N runs; numba: N runs of the @njit loop called from an @njit
  loop, after the JIT warm-up.
- the 1000-run campaign paper-robustness-mc: mmauv end to end (`mmauv campaign
  paper-robustness-mc --force --out DIR --no-plots --threads T`: process, runs, journal,
  runs.csv, aggregate.json, the 3 worst runs re-run and written in full) against the numba prange
  batch (the draws from a seeded numpy generator, the 1000 runs, the metrics array), with 2
  threads and with 1.

numba runs twice over: with math.sin / math.cos (the platform's libm, what a researcher writes)
and with msun.py (the sin/cos algorithms of the Rust `libm` crate mmauv uses, which makes the two
bit-identical; see check.py).
"""

import argparse
import datetime
import importlib.util
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
STEPS = 10_000  # RK4 steps per 1000 s run (h = 0.1 s)

try:
    import numba
    import numpy as np
    HAVE_NUMBA = True
    NUMBA_MISSING = ""
except ImportError as e:
    HAVE_NUMBA = False
    NUMBA_MISSING = str(e)


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def load(sin):
    """numba_loop.py compiled with the given sin/cos ("platform" or "msun")."""
    os.environ["MMAUV_PEERS_SIN"] = sin
    spec = importlib.util.spec_from_file_location("numba_loop_" + sin,
                                                  os.path.join(HERE, "numba_loop.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def wall(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        m = re.search(r"Model name:\s*(.+)", out)
        if m:
            return m.group(1).strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


class Samples:
    def __init__(self):
        self.v = {}

    def add(self, key, x):
        self.v.setdefault(key, []).append(x)

    def min(self, key):
        return min(self.v[key]) if key in self.v else None

    def spread(self, key):
        """(median / min - 1) and (max / min - 1)."""
        xs = self.v.get(key)
        if not xs:
            return None
        lo = min(xs)
        return statistics.median(xs) / lo - 1.0, max(xs) / lo - 1.0


def make_repeat(nl):
    """An @njit loop running `simulate` n times (like profile_run's loop in Rust)."""
    @numba.njit
    def repeat(n, P, C, G, R, D, S, X0, out, rec):
        acc = 0.0
        for _ in range(n):
            nl.simulate(P, C, G, R, D, S, X0, out, rec)
            acc += out[2]
        return acc
    return repeat


def main():
    ap = argparse.ArgumentParser(description="mmauv vs numba, one sitting")
    ap.add_argument("--mmauv", required=True, help="the mmauv binary")
    ap.add_argument("--profile-run", required=True,
                    help="the profile_run example binary (target/release/examples/profile_run)")
    ap.add_argument("--reps", type=int, default=7, help="repetitions (minimum taken)")
    ap.add_argument("--runs", type=int, default=200,
                    help="1000 s runs per repetition for the per-step figures")
    ap.add_argument("--campaign-reps", type=int, default=5)
    ap.add_argument("--no-msun", action="store_true", help="time only the math.sin variant")
    a = ap.parse_args()
    exe = os.path.abspath(a.mmauv)
    prof = os.path.abspath(a.profile_run)

    tmp = tempfile.mkdtemp(prefix="mmauv-peers-bench-")
    scen = {}
    for name, preset, stops in (("nominal-nostops", "paper-nominal", False),
                                ("nominal-stops", "paper-nominal", True),
                                ("robustness-stops", "paper-robustness", True)):
        text = subprocess.run([exe, "show", preset], check=True, capture_output=True,
                              text=True).stdout
        text, n = re.subn(r"(?m)^end_stops = \w+",
                          "end_stops = %s" % ("true" if stops else "false"), text)
        assert n == 1, "end_stops line not found in `mmauv show %s`" % preset
        path = os.path.join(tmp, name + ".toml")
        with open(path, "w") as fh:
            fh.write(text)
        scen[name] = (path, tomllib.loads(text))

    variants = []
    if HAVE_NUMBA:
        numba.set_num_threads(2)
        for sin in (("platform",) if a.no_msun else ("platform", "msun")):
            log("compiling the numba loop (%s sin) ..." % sin)
            nl = load(sin)
            t0 = time.perf_counter()
            nl.run(scen["nominal-nostops"][1])
            jit_sim = time.perf_counter() - t0
            repeat = make_repeat(nl)
            args = {}
            for name, (_, sc) in scen.items():
                P, C, G, R, D, S, X0, _ = nl.setup(sc)
                args[name] = (P, C, G, R, D, S, X0, np.empty(nl.N_METRICS),
                              np.empty((0, len(nl.RECORD))))
                repeat(1, *args[name])
            base = scen["robustness-stops"][1]
            t0 = time.perf_counter()
            err, ph = nl.draws(8, seed=1)
            nl.campaign(*nl.campaign_args(base, err, ph))
            jit_campaign = time.perf_counter() - t0
            variants.append(dict(sin=sin, nl=nl, repeat=repeat, args=args, base=base,
                                 jit_sim=jit_sim, jit_campaign=jit_campaign))
        log("numba %s, threading layer %s" % (numba.__version__, numba.threading_layer()))
    else:
        log("numba is NOT installed (%s): timing mmauv only. pip install numba numpy"
            % NUMBA_MISSING)

    s = Samples()
    mc_out = os.path.join(tmp, "mc")
    for rep in range(a.reps):
        log("repetition %d/%d" % (rep + 1, a.reps))
        for name, (path, _) in scen.items():
            s.add(("mmauv0", name), wall([prof, path, "0"]))
            s.add(("mmauv", name), wall([prof, path, str(a.runs)]))
            for v in variants:
                t0 = time.perf_counter()
                v["repeat"](a.runs, *v["args"][name])
                s.add((v["sin"], name), time.perf_counter() - t0)
        if rep < a.campaign_reps:
            for threads in (2, 1):
                s.add(("mmauv-mc", threads),
                      wall([exe, "campaign", "paper-robustness-mc", "--force", "--out", mc_out,
                            "--no-plots", "--threads", str(threads)]))
                for v in variants:
                    numba.set_num_threads(threads)
                    t0 = time.perf_counter()
                    err, ph = v["nl"].draws(1000, seed=1)
                    res = v["nl"].campaign(*v["nl"].campaign_args(v["base"], err, ph))
                    s.add((v["sin"] + "-mc", threads), time.perf_counter() - t0)
                    assert res.shape[0] == 1000 and np.all(res[:, 0] == 0)
                    numba.set_num_threads(2)

    # ---------------------------------------------------------------------- table
    def per_step(key_run, key_zero=None):
        t = s.min(key_run)
        if key_zero is not None:
            t -= s.min(key_zero)
        return 1e9 * t / (a.runs * STEPS)

    def noise(*keys):
        """median / min - 1 (max / min - 1) per column."""
        parts = []
        for k in keys:
            sp = s.spread(k)
            if sp and len(s.v[k]) > 1:
                parts.append("+%.0f%% (+%.0f%%)" % (100 * sp[0], 100 * sp[1]))
            elif sp:
                parts.append("1 sample")
        return ", ".join(parts)

    cols = ["mmauv"] + ["numba (%s)" % ("math.sin" if v["sin"] == "platform" else
                                        "msun sin, bit-identical") for v in variants]
    lines = []
    lines.append("| | " + " | ".join(cols) + (" | numba / mmauv |" if variants else " |")
                 + " spread per column: median (max) over min |")
    lines.append("|---" * (len(cols) + 1 + (1 if variants else 0) + 1) + "|")
    labels = {"nominal-nostops": "ns per closed-loop step, paper-nominal, end stops off",
              "nominal-stops": "ns per closed-loop step, paper-nominal, end stops on",
              "robustness-stops": "ns per closed-loop step, paper-robustness (end stops, "
                                  "3 disturbance sines)"}
    for name in scen:
        m = per_step(("mmauv", name), ("mmauv0", name))
        row = ["%.0f" % m]
        ratios = []
        for v in variants:
            n = per_step((v["sin"], name))
            row.append("%.0f" % n)
            ratios.append("%.2f" % (n / m))
        lines.append("| %s | %s |%s %s |" % (labels[name], " | ".join(row),
                                             (" " + " / ".join(ratios) + " |") if variants
                                             else "",
                                             noise(("mmauv", name),
                                                   *[(v["sin"], name) for v in variants])))
    for threads in (2, 1):
        m = s.min(("mmauv-mc", threads))
        row = ["%.2f s" % m]
        ratios = []
        for v in variants:
            n = s.min((v["sin"] + "-mc", threads))
            row.append("%.2f s" % n)
            ratios.append("%.2f" % (n / m))
        lines.append("| paper-robustness-mc, 1000 runs, %d thread%s (mmauv end to end; numba "
                     "batch) | %s |%s %s |"
                     % (threads, "s" if threads > 1 else "", " | ".join(row),
                        (" " + " / ".join(ratios) + " |") if variants else "",
                        noise(("mmauv-mc", threads),
                              *[(v["sin"] + "-mc", threads) for v in variants])))
    m1, m2 = s.min(("mmauv-mc", 1)), s.min(("mmauv-mc", 2))
    row = ["%.2fx" % (m1 / m2)]
    for v in variants:
        row.append("%.2fx" % (s.min((v["sin"] + "-mc", 1)) / s.min((v["sin"] + "-mc", 2))))
    lines.append("| campaign speed-up, 1 -> 2 threads | %s |%s |"
                 % (" | ".join(row), " |" if variants else ""))
    if variants:
        lines.append("| numba JIT compile, first call: one run / prange batch | | %s | | |"
                     % " | ".join("%.1f s / %.1f s" % (v["jit_sim"], v["jit_campaign"])
                                  for v in variants))

    print("# mmauv vs numba, %s\n" % datetime.date.today().isoformat())
    print("Machine: %s, %d logical CPUs, %s; Python %s, numba %s%s.\n"
          % (cpu_model(), os.cpu_count(), platform.platform(), platform.python_version(),
             numba.__version__ if HAVE_NUMBA else "NOT INSTALLED",
             (" (threading layer %s)" % numba.threading_layer()) if HAVE_NUMBA else ""))
    if not HAVE_NUMBA:
        print("**numba is not installed** (`%s`): only mmauv was timed. "
              "`pip install numba numpy` and run again.\n" % NUMBA_MISSING)
    print("Minimum of %d repetitions (%d for the campaigns), mmauv and numba alternating; "
          "per-step figures over %d runs of 1000 s (10,000 steps each); mmauv per step = "
          "(`profile_run FILE %d` - `profile_run FILE 0`) / %d steps.\n"
          % (a.reps, min(a.reps, a.campaign_reps), a.runs, a.runs, a.runs * STEPS))
    print("\n".join(lines))
    print("\nmmauv binary: %s; profile_run: %s" % (exe, prof))
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
