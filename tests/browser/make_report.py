#!/usr/bin/env python3
"""Build an mmauv HTML report from output folders: the reference writer of the report format.

The format is specified in crates/mmauv/src/report/FORMAT.md; the Rust side writes the same
data. Standard library only.

    make_report.py run RUN_DIR -o report.html
    make_report.py campaign CAMPAIGN_DIR -o report.html
    make_report.py compare RUN_DIR RUN_DIR [...] [--label NAME ...] -o report.html

A run folder holds timeseries.csv, summary.json and scenario.toml (what `mmauv run` writes);
a campaign folder holds aggregate.json, campaign.toml, its PNG plots and worst/NN-runI/ run
folders (what `mmauv campaign` writes). `--json FILE` also writes the bare data object.
"""

import argparse
import base64
import csv
import json
import math
import os
import sys
import tomllib

FORMAT = "mmauv-report"
VERSION = 1
HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATE_DIR = os.path.join(HERE, "..", "..", "crates", "mmauv", "src", "report")

# Placeholders of viewer.html, replaced in this order (see FORMAT.md, "Assembling the page").
CSS_TOKEN = "@@MMAUV_CSS@@"
JS_TOKEN = "@@MMAUV_JS@@"
DATA_TOKEN = "@@MMAUV_DATA@@"

# Columns written for each run, in this order, when the time series has them.
# Required by the viewer: t, x, y, theta, s, F, x_d, y_d.
COLUMNS = ["t", "x", "y", "theta", "u", "s", "s_c", "F", "x_d", "y_d", "ex", "ey",
           "at_stop", "contacts"]
REQUIRED = ["t", "x", "y", "theta", "s", "F", "x_d", "y_d"]
INTEGER_COLUMNS = {"at_stop", "contacts"}
SIG_DIGITS = 6          # significant digits at a column's largest magnitude
T_DECIMALS = 6          # t is rounded to 1 microsecond
MAX_ROWS = 10001        # rows kept per run (more are decimated by a stride)

# Summary fields of the visible table of a comparison, in this order (all are in a collapsed one).
COMPARE_KEYS = ["status", "max_abs_ex_settled", "max_abs_ey_settled", "rms_ex_settled", "rms_ey_settled",
                "final_ex", "final_ey", "max_abs_s", "frac_s_saturated", "end_stop_contacts",
                "time_at_stop", "f_min", "f_max", "frac_f_saturated", "diverged_at"]

DEFAULT_LENGTH = 2.0    # hull length [m] when scenario.toml has no vehicle.length
DEFAULT_DIAMETER = 0.4  # hull diameter [m] when scenario.toml has no vehicle.diameter


class Raw(str):
    """Text already in JSON form (number arrays formatted by format_column)."""


def to_json(obj):
    """json.dumps with Raw pieces spliced in verbatim."""
    if isinstance(obj, Raw):
        return str(obj)
    if isinstance(obj, dict):
        return "{" + ",".join(json.dumps(str(k)) + ":" + to_json(v) for k, v in obj.items()) + "}"
    if isinstance(obj, (list, tuple)):
        return "[" + ",".join(to_json(v) for v in obj) + "]"
    if isinstance(obj, float) and not math.isfinite(obj):
        return "null"
    return json.dumps(obj, ensure_ascii=False)


def decimals_for(name, values):
    """Decimal places a column is written with (FORMAT.md, "Numbers")."""
    if name in INTEGER_COLUMNS:
        return 0
    if name == "t":
        return T_DECIMALS
    peak = max((abs(v) for v in values if math.isfinite(v)), default=0.0)
    if peak == 0.0:
        return 0
    return min(15, max(0, SIG_DIGITS - 1 - math.floor(math.log10(peak))))


def format_number(v, decimals):
    if not math.isfinite(v):
        return "null"
    text = f"{v:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    if text in ("-0", ""):
        text = "0"
    return text


def format_column(name, values):
    d = decimals_for(name, values)
    return Raw("[" + ",".join(format_number(v, d) for v in values) + "]")


def read_timeseries(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        cols = {h: [] for h in header}
        for row in reader:
            for h, cell in zip(header, row):
                cols[h].append(float(cell) if cell.strip() != "" else math.nan)
    return cols


def decimate(cols, max_rows):
    n = len(cols["t"])
    if n <= max_rows:
        return cols, None
    stride = math.ceil((n - 1) / (max_rows - 1))
    keep = list(range(0, n, stride))
    if keep[-1] != n - 1:
        keep.append(n - 1)
    out = {}
    for name, values in cols.items():
        if name == "at_stop":
            # keep a contact visible: a kept row shows a stop if any dropped row since the
            # previous kept row had one
            merged, prev = [], 0
            for k in keep:
                window = values[prev + 1:k + 1] if k > 0 else values[:1]
                nz = [v for v in window if v != 0 and math.isfinite(v)]
                merged.append(nz[-1] if nz else values[k])
                prev = k
            out[name] = merged
        else:
            out[name] = [values[k] for k in keep]
    return out, {"rows_in": n, "stride": stride,
                 "note": f"1 row in {stride} kept, of {n} (and the last)"}


def read_run(folder, label=None, run_id=None, max_rows=MAX_ROWS):
    cols = read_timeseries(os.path.join(folder, "timeseries.csv"))
    missing = [c for c in REQUIRED if c not in cols]
    if missing:
        sys.exit(f"{folder}: timeseries.csv lacks the columns {', '.join(missing)}")
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(folder, "scenario.toml")) as f:
        toml_text = f.read()
    scenario = tomllib.loads(toml_text)
    vehicle_tab = scenario.get("vehicle", {})
    mass_tab = scenario.get("moving_mass", {})
    thruster_tab = scenario.get("thruster", {})
    assumed = []
    if "length" not in vehicle_tab:
        assumed.append("vehicle.length")
    if "diameter" not in vehicle_tab:
        assumed.append("vehicle.diameter")
    vehicle = {
        "length": float(vehicle_tab.get("length", DEFAULT_LENGTH)),
        "diameter": float(vehicle_tab.get("diameter", DEFAULT_DIAMETER)),
        "slot_length": float(mass_tab.get("slot_length", 0.2)),
    }
    if "f_max" in thruster_tab:
        vehicle["f_max"] = float(thruster_tab["f_max"])
    if "end_stops" in mass_tab:
        vehicle["end_stops"] = bool(mass_tab["end_stops"])

    cols, decimated = decimate(cols, max_rows)
    columns = {name: format_column(name, cols[name]) for name in COLUMNS if name in cols}
    name = scenario.get("name", os.path.basename(os.path.normpath(folder)))
    return {
        "id": run_id or os.path.basename(os.path.normpath(folder)),
        "label": label or name,
        "name": name,
        "description": scenario.get("description", ""),
        "vehicle": vehicle,
        "assumed": assumed,
        "summary": summary,
        "scenario_toml": toml_text,
        "rows": len(cols["t"]),
        "decimated": decimated,
        "columns": columns,
    }


def image(path, title):
    with open(path, "rb") as f:
        payload = base64.b64encode(f.read()).decode("ascii")
    return {"title": title, "src": "data:image/png;base64," + payload, "alt": title}


def pretty(v):
    if isinstance(v, float):
        return float(f"{v:.6g}")
    return v


def campaign_data(folder, max_rows):
    with open(os.path.join(folder, "aggregate.json")) as f:
        agg = json.load(f)
    spec = {}
    if os.path.exists(os.path.join(folder, "campaign.toml")):
        with open(os.path.join(folder, "campaign.toml"), "rb") as f:
            spec = tomllib.load(f)
    by = spec.get("keep", {}).get("by", "value")
    success = agg.get("success", {})
    criterion = success.get("criterion", {})
    ci = success.get("ci95") or [None, None]
    outcome_rows = [
        ["runs", agg.get("runs")],
        ["ok", agg.get("ok")],
        ["diverged", agg.get("diverged")],
        ["invalid", agg.get("invalid")],
        ["success criterion", ", ".join(f"{k} \u2264 {v}" for k, v in criterion.items()) or "none"],
        ["successful runs", success.get("count")],
        ["success rate", pretty(success.get("rate"))],
        ["95% interval (Wilson)", f"[{ci[0]:.4g}, {ci[1]:.4g}]" if ci[0] is not None else "n/a"],
    ]
    stats = ["count", "mean", "min", "p5", "p50", "p95", "max"]
    metrics = agg.get("metrics", {})
    metric_rows = [[m] + [pretty(s.get(k)) for k in stats] for m, s in metrics.items()]
    chosen = [m for m in spec.get("metrics", []) if m in metrics]
    tables = [{"title": "Outcome", "columns": ["", "value"], "rows": outcome_rows}]
    if chosen:
        tables.append({"title": f"Chosen metrics over the {agg.get('runs')} runs",
                       "columns": ["metric"] + stats,
                       "rows": [[m] + [pretty(metrics[m].get(k)) for k in stats] for m in chosen]})
    tables.append({"title": f"Every metric over the {agg.get('runs')} runs", "columns": ["metric"] + stats,
                   "rows": metric_rows, "collapsed": bool(chosen),
                   "note": "p5, p50, p95: the 5th, 50th and 95th percentiles"})
    runs = []
    worst = agg.get("worst", [])
    if worst:
        tables.insert(1, {"title": f"Kept runs (worst by {by}), playable below",
                          "columns": ["rank", "run", by, "folder"],
                          "rows": [[k + 1, w["index"], pretty(w["value"]), w["folder"]]
                                   for k, w in enumerate(worst)]})
    for k, w in enumerate(worst):
        label = f"worst #{k + 1}: run {w['index']} ({by} = {w['value']:.4g})"
        runs.append(read_run(os.path.join(folder, w["folder"]), label=label,
                             run_id=os.path.basename(w["folder"]), max_rows=max_rows))
    images = []
    for name in sorted(os.listdir(folder)):
        if name.endswith(".png"):
            images.append(image(os.path.join(folder, name), os.path.splitext(name)[0]))
    return {
        "kind": "campaign",
        "title": f"Campaign {agg.get('name', os.path.basename(os.path.normpath(folder)))}",
        "subtitle": spec.get("description", ""),
        "tables": tables,
        "images": images,
        "runs": runs,
        "overlay": False,
    }


def compare_data(folders, labels, max_rows):
    runs = []
    for k, folder in enumerate(folders):
        label = labels[k] if k < len(labels) else None
        runs.append(read_run(folder, label=label, run_id=f"{k + 1:02}-{os.path.basename(os.path.normpath(folder))}",
                             max_rows=max_rows))
    keys = []
    for r in runs:
        for key, v in r["summary"].items():
            if key not in keys and (isinstance(v, (int, float)) or v is None or isinstance(v, str)):
                keys.append(key)
    columns = ["metric"] + [r["label"] for r in runs]
    rows = [[key] + [pretty(r["summary"].get(key)) for r in runs] for key in keys]
    key_rows = [row for row in rows if row[0] in COMPARE_KEYS]
    key_rows.sort(key=lambda row: COMPARE_KEYS.index(row[0]))
    names = sorted({r["name"] for r in runs})
    return {
        "kind": "compare",
        "title": "Comparison of " + ", ".join(r["label"] for r in runs),
        "subtitle": "scenario " + " / ".join(names),
        "tables": [{"title": "Key figures of each run", "columns": columns, "rows": key_rows},
                   {"title": "Every summary field of each run", "columns": columns, "rows": rows,
                    "collapsed": True}],
        "images": [],
        "runs": runs,
        "overlay": True,
    }


def run_data(folder, max_rows):
    run = read_run(folder, max_rows=max_rows)
    return {
        "kind": "run",
        "title": f"Run {run['name']}",
        "subtitle": run["description"],
        "tables": [],
        "images": [],
        "runs": [run],
        "overlay": False,
    }


def assemble(data, template_dir=TEMPLATE_DIR):
    """The page: viewer.html with the CSS, the JS and the escaped JSON put in (FORMAT.md)."""
    def read(name):
        with open(os.path.join(template_dir, name), encoding="utf-8") as f:
            return f.read()
    html, css, js = read("viewer.html"), read("viewer.css"), read("viewer.js")
    for token in (CSS_TOKEN, JS_TOKEN, DATA_TOKEN):
        if html.count(token) != 1:
            sys.exit(f"viewer.html must hold {token} exactly once")
        if token in css or token in js:
            sys.exit(f"viewer.css and viewer.js must not hold {token}")
    if "</style" in css.lower() or "</script" in js.lower():
        sys.exit("viewer.css/viewer.js must not contain </style or </script")
    payload = to_json(data).replace("<", "\\u003c")
    html = html.replace(CSS_TOKEN, css).replace(JS_TOKEN, js).replace(DATA_TOKEN, payload)
    return html, payload


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("kind", choices=["run", "campaign", "compare"])
    p.add_argument("folders", nargs="+")
    p.add_argument("-o", "--out", required=True, help="report.html to write")
    p.add_argument("--label", action="append", default=[], help="label of each compared run, in order")
    p.add_argument("--title", help="replace the report's title")
    p.add_argument("--max-rows", type=int, default=MAX_ROWS, help=f"rows kept per run (default {MAX_ROWS})")
    p.add_argument("--json", help="also write the bare data object here")
    p.add_argument("--template-dir", default=TEMPLATE_DIR, help="folder of viewer.html/.css/.js")
    a = p.parse_args()
    if a.max_rows < 2:
        p.error("--max-rows must be at least 2")
    if a.kind == "run":
        if len(a.folders) != 1:
            p.error("run takes one folder")
        body = run_data(a.folders[0], a.max_rows)
    elif a.kind == "campaign":
        if len(a.folders) != 1:
            p.error("campaign takes one folder")
        body = campaign_data(a.folders[0], a.max_rows)
    else:
        body = compare_data(a.folders, a.label, a.max_rows)
    data = {"format": FORMAT, "version": VERSION, "generator": "make_report.py"}
    data.update(body)
    if a.title:
        data["title"] = a.title
    html, payload = assemble(data, a.template_dir)
    with open(a.out, "w", encoding="utf-8") as f:
        f.write(html)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            f.write(payload)
    runs = data["runs"]
    print(f"{a.out}: {len(html.encode('utf-8'))} bytes, data {len(payload.encode('utf-8'))} bytes, "
          f"{len(runs)} run(s), {sum(r['rows'] for r in runs)} rows")


if __name__ == "__main__":
    main()
