#!/usr/bin/env python3
"""Times campaigns in SIMD lanes against the same campaigns with `--scalar`, side by side.

    python3 benches/lanes_vs_scalar.py --mmauv target/release/mmauv [--reps 5] [--threads 2]

For each campaign below, `mmauv campaign NAME --force --no-plots --no-report --threads T`
end to end (process, runs, journal, runs.csv, aggregate.json, the worst runs re-run and
written), once in the lanes of the CPU's best instruction set and once with `--scalar`,
alternating in each repetition; the minimum of the repetitions. Prints a markdown table on
stdout (and checks that both engines wrote the same runs.csv). The PID and the LQR campaigns
are paper-robustness-mc with the controller replaced (`--set controller={kind=...}`: the
controller's defaults, its model errors drawn by the campaign).
"""

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time

ENV = {k: v for k, v in os.environ.items() if k != "RUST_BACKTRACE"}

CAMPAIGNS = [
    ("paper-robustness-mc", "paper-robustness-mc", []),
    ("rigid-body-robustness-mc", "rigid-body-robustness-mc", []),
    ("PID: paper-robustness-mc, controller.kind = pid", "paper-robustness-mc",
     ["--set", "controller={kind='pid'}"]),
    ("LQR: paper-robustness-mc, controller.kind = lqr", "paper-robustness-mc",
     ["--set", "controller={kind='lqr'}"]),
]


def wall(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    t = time.perf_counter() - t0
    if p.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    return t, p.stdout + p.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mmauv", required=True)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, name, extra in CAMPAIGNS:
            times = {"lanes": [], "scalar": []}
            note = ""
            for rep in range(a.reps):
                for engine in ("lanes", "scalar"):
                    out = os.path.join(tmp, f"{len(rows)}-{engine}")
                    cmd = [a.mmauv, "campaign", name, "--force", "--out", out, "--no-plots",
                           "--no-report", "--threads", str(a.threads), *extra]
                    if engine == "scalar":
                        cmd.append("--scalar")
                    t, err = wall(cmd)
                    times[engine].append(t)
                    if engine == "lanes":
                        note = next((l for l in err.splitlines() if " runs in " in l), note)
                    print(f"{label} {engine} rep {rep}: {t:.3f} s", file=sys.stderr)
            same = open(os.path.join(tmp, f"{len(rows)}-lanes", "runs.csv"), "rb").read() == \
                open(os.path.join(tmp, f"{len(rows)}-scalar", "runs.csv"), "rb").read()
            if not same:
                sys.exit(f"{label}: runs.csv differs between the engines")
            lanes, scalar = min(times["lanes"]), min(times["scalar"])
            rows.append((label, lanes, scalar, note.strip()))
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"{a.threads} threads, minimum of {a.reps}, alternating")
    print()
    print("| campaign (1000 runs) | lanes | `--scalar` | scalar / lanes | what mmauv said |")
    print("|---|---|---|---|---|")
    for label, lanes, scalar, note in rows:
        print(f"| {label} | {lanes:.2f} s | {scalar:.2f} s | **{scalar / lanes:.2f}** | {note} |")


main()
