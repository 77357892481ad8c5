#!/usr/bin/env python3
"""Correctness check of the numba peer (numba_loop.py) against mmauv.

    python3 benches/peers/check.py --mmauv PATH/TO/mmauv [--campaign]

Runs the presets with mmauv (`mmauv run ... --out DIR --no-plots`) and with the numba loop,
and reports the largest difference of x, y, theta, s over every row of timeseries.csv, and of
the summary metrics. With --campaign it also runs `mmauv campaign paper-robustness-mc`, feeds
the model errors and phases mmauv drew (its journal runs.jsonl) to the numba prange batch and
compares the per-run metrics. Both numba variants are checked: msun sin/cos (bit-comparable) and
math.sin/math.cos. Exit code 1 if the msun variant differs by more than 1e-9 m in x, y or s.
"""

import argparse
import csv
import decimal
import json
import os
import subprocess
import sys
import tempfile
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

try:
    import numba  # noqa: F401
    import numpy as np
except ImportError as e:  # numba (or numpy) missing
    sys.exit("numba is not installed (%s): pip install numba numpy" % e)


def load(sin):
    """numba_loop.py compiled with the given sin/cos ("platform" or "msun")."""
    import importlib.util
    os.environ["MMAUV_PEERS_SIN"] = sin
    spec = importlib.util.spec_from_file_location("numba_loop_" + sin,
                                                  os.path.join(HERE, "numba_loop.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


TOL = 1e-9
CASES = [  # (label, preset, end stops)
    ("paper-nominal, end stops off", "paper-nominal", False),
    ("paper-nominal, end stops on", "paper-nominal", True),
    ("paper-robustness, end stops on", "paper-robustness", True),
    ("paper-robustness, end stops off", "paper-robustness", False),
]
COMPARED = ("x", "y", "theta", "s")
SUMMARY_KEYS = ("max_abs_ex", "max_abs_ey", "rms_ex", "rms_ey", "max_abs_ex_settled",
                "max_abs_ey_settled", "rms_ex_settled", "rms_ey_settled", "max_abs_s",
                "frac_s_saturated", "end_stop_contacts", "time_at_stop")


def show(exe, preset):
    return tomllib.loads(subprocess.run([exe, "show", preset], check=True, capture_output=True,
                                        text=True).stdout)


def read_csv(path, cols):
    with open(path, newline="") as fh:
        rd = csv.DictReader(fh)
        rows = list(rd)
    return {c: np.array([float(r[c]) for r in rows]) for c in cols}


def check_runs(nl, exe, tmp):
    worst = 0.0
    lines = ["| case | rows | max abs diff x (m) | y (m) | theta (rad) | s (m) | "
             "summary metrics: max rel. diff | end-stop contacts mmauv / numba |",
             "|---|---|---|---|---|---|---|---|"]
    for label, preset, stops in CASES:
        out = os.path.join(tmp, "%s-%s" % (preset, "stops" if stops else "nostops"))
        if not os.path.exists(os.path.join(out, "summary.json")):
            subprocess.run([exe, "run", preset, "--set",
                            "moving_mass.end_stops=%s" % ("true" if stops else "false"),
                            "--out", out, "--no-plots"], check=True, capture_output=True)
        ts = read_csv(os.path.join(out, "timeseries.csv"), ("t",) + COMPARED)
        with open(os.path.join(out, "summary.json")) as fh:
            summ = json.load(fh)
        scenario = show(exe, preset)
        metrics, rec = nl.run(scenario, record=True, end_stops=stops)
        n = len(ts["t"])
        # mmauv writes each time stamped to the decimals of the step (`0.3`, where `3 * 0.1` is
        # `0.30000000000000004`); the numba loop keeps `index * h`, as both compute with.
        decimals = -decimal.Decimal(repr(float(scenario["simulation"]["step"]))).normalize() \
            .as_tuple().exponent
        scale = 10.0 ** max(decimals, 0)
        stamped = np.round(rec[:, 0] * scale) / scale if decimals <= 15 else rec[:, 0]
        assert rec.shape[0] == n and np.array_equal(stamped, ts["t"]), "sample times differ"
        diffs = [float(np.max(np.abs(rec[:, nl.RECORD.index(c)] - ts[c]))) for c in COMPARED]
        worst = max(worst, diffs[0], diffs[1], diffs[3])
        rel = 0.0
        for k in SUMMARY_KEYS:
            a, b = float(summ[k]), float(metrics[k])
            rel = max(rel, abs(a - b) / max(abs(a), 1e-300) if a != b else 0.0)
        lines.append("| %s | %d | %.1e | %.1e | %.1e | %.1e | %.1e | %d / %d |"
                     % (label, n, diffs[0], diffs[1], diffs[2], diffs[3], rel,
                        summ["end_stop_contacts"], metrics["end_stop_contacts"]))
    return worst, lines


def check_campaign(nl, exe, tmp):
    """The numba batch on the values mmauv drew, against mmauv's per-run metrics. The exact
    values are those of the journal runs.jsonl (written from the f64 values by ryu); runs.csv
    is written from the journal parsed back by serde_json, whose default float parser can be
    off by an ulp, so its values are compared with the journal's too."""
    out = os.path.join(tmp, "mc")
    if not os.path.exists(os.path.join(out, "runs.csv")):
        subprocess.run([exe, "campaign", "paper-robustness-mc", "--force", "--out", out,
                        "--no-plots"], check=True, capture_output=True)
    with open(os.path.join(out, "runs.csv"), newline="") as fh:
        rd = csv.reader(fh)
        header = next(rd)
        csv_rows = sorted(rd, key=lambda r: int(r[0]))
    status_col = header.index("status")
    value_keys = header[1:status_col]
    metric_keys = header[status_col + 2:-1]
    with open(os.path.join(out, "runs.jsonl")) as fh:
        journal = sorted((json.loads(line) for line in fh if line.strip()), key=lambda r: r["i"])
    values = np.array([r["values"] for r in journal], dtype=np.float64)
    nan = float("nan")
    # The journal keeps the controller's counters apart from its metrics; runs.csv has them
    # among the metric columns.
    counters = list(journal[0]["counters"])
    metric_keys = [k for k in metric_keys if k not in counters] + counters
    metrics = np.array([[nan if x is None else x for x in r["metrics"]]
                        + [float(r["counters"][c]) for c in counters] for r in journal])
    col = {k: i for i, k in enumerate(value_keys)}
    errors = values[:, [col["controller.model_error.%s" % k] for k in nl.PARAM_KEYS]]
    phases = values[:, [col["disturbance.%s[0].phase" % c] for c in ("surge", "heave", "pitch")]]
    res = nl.campaign(*nl.campaign_args(show(exe, "paper-robustness"), errors, phases))
    lines = ["| metric over %d runs | runs differing | max abs diff | mmauv mean | numba mean |"
             % len(journal), "|---|---|---|---|---|"]
    n_diff_total = 0
    for j, k in enumerate(metric_keys):
        if k not in nl.METRICS:
            continue
        a, b = metrics[:, j], res[:, nl.METRICS.index(k)]
        both = ~(np.isnan(a) & np.isnan(b))
        nd = int(np.sum(a[both] != b[both]))
        n_diff_total += nd
        if k in ("max_abs_ex_settled", "max_abs_ey_settled", "rms_ex", "rms_ey", "max_abs_s",
                 "frac_s_saturated", "end_stop_contacts", "time_at_stop"):
            lines.append("| %s | %d | %.1e | %.6g | %.6g |"
                         % (k, nd, float(np.nanmax(np.abs(a - b))), np.nanmean(a),
                            np.nanmean(b)))
    succ_m = sum(r[status_col + 1] == "true" for r in csv_rows)
    ix, iy = nl.METRICS.index("max_abs_ex_settled"), nl.METRICS.index("max_abs_ey_settled")
    succ_n = int(np.sum((res[:, 0] == 0) & (res[:, ix] <= 0.3) & (res[:, iy] <= 0.3)))
    lines.append("| successes (settled errors <= 0.3 m) | | | %d | %d |" % (succ_m, succ_n))
    csv_vals = np.array([[float(x) for x in r[1:status_col]] for r in csv_rows])
    lines.append("")
    lines.append("all %d metrics x %d runs: %d values differ from mmauv's journal"
                 % (len([k for k in metric_keys if k in nl.METRICS]), len(journal),
                    n_diff_total))
    lines.append("runs.csv vs runs.jsonl: %d of %d drawn values differ (largest relative "
                 "difference %.1e)" % (int(np.sum(csv_vals != values)), values.size,
                                       float(np.max(np.abs(csv_vals - values) /
                                                    np.maximum(np.abs(values), 1e-300)))))
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mmauv", required=True, help="path of the mmauv binary")
    ap.add_argument("--campaign", action="store_true",
                    help="also compare the 1000-run campaign on mmauv's own draws")
    a = ap.parse_args()
    exe = os.path.abspath(a.mmauv)
    worst_msun = None
    with tempfile.TemporaryDirectory(prefix="mmauv-peers-") as tmp:
        for sin, what in (("msun", "msun.py, the sin/cos algorithms of mmauv's `libm`"),
                          ("platform", "math.sin/math.cos, the platform's libm")):
            nl = load(sin)
            worst, lines = check_runs(nl, exe, tmp)
            if sin == "msun":
                worst_msun = worst
            print("## numba loop with %s vs mmauv, every row of timeseries.csv\n" % what)
            print("\n".join(lines))
            print("\nlargest difference of x, y or s: %.1e m (issue: <= %.0e m): %s\n"
                  % (worst, TOL, "ok" if worst <= TOL else "over"))
            if a.campaign:
                print("### paper-robustness-mc: numba batch (%s sin) on mmauv's draws vs "
                      "mmauv's per-run metrics\n" % sin)
                print("\n".join(check_campaign(nl, exe, tmp)) + "\n")
    # the bit-comparable variant must agree; the platform-sin variant is reported only
    return 0 if worst_msun <= TOL else 1


if __name__ == "__main__":
    sys.exit(main())
