#!/usr/bin/env python3
"""Check the report mmauv wrote against the format's reference writer, field by field.

    check_format.py run RUN_DIR            # RUN_DIR/report.html against make_report.py run RUN_DIR
    check_format.py campaign CAMPAIGN_DIR  # CAMPAIGN_DIR/report.html against make_report.py campaign

The data object embedded in the Rust-written report.html is compared with the one
make_report.py builds from the same folder: every key of the page, its tables and images, and
of each run (id, label, vehicle, summary, scenario_toml, rows, decimated, every column). Column
numbers must agree within the rounding of FORMAT.md (half a unit of the column's last decimal
place; both round the same doubles, so nearly all agree exactly). Where the Rust side thins a
run's rows (a stride that doubles, or a lower row limit in a page of many runs), make_report.py
is given the row limit that makes the same stride. Differences the format allows:

- `generator` names the writer;
- a single run's `id` is its scenario's name; make_report.py takes the folder's name;
- `assumed`: the Rust side lists the hull keys the user's scenario did not give; make_report.py
  reads the resolved scenario.toml, which states them, so lists none.

Exit status 0 when everything matches, 1 with the differences listed otherwise.
Standard library only.
"""

import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_report  # noqa: E402

DATA = re.compile(r'<script type="application/json" id="mmauv-data">(.*?)</script>', re.S)


def embedded(path):
    with open(path, encoding="utf-8") as f:
        html = f.read()
    m = DATA.search(html)
    if not m:
        sys.exit(f"{path}: no mmauv-data element")
    if "<" in m.group(1):
        sys.exit(f"{path}: the embedded data holds a raw '<' (FORMAT.md: write it \\u003c)")
    return json.loads(m.group(1))


def same_number(a, b, tol):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= tol


class Diff:
    def __init__(self):
        self.problems = []
        self.checked = 0
        self.exact = 0
        self.numbers = 0

    def add(self, where, what):
        self.problems.append(f"{where}: {what}")

    def equal(self, where, rust, ref):
        self.checked += 1
        if rust != ref:
            self.add(where, f"mmauv {short(rust)} != make_report.py {short(ref)}")


def short(v):
    s = json.dumps(v)
    return s if len(s) < 120 else s[:117] + "..."


def compare_value(d, where, rust, ref):
    """Structural equality, floats within 1e-9 relative (tables are rounded to 6 digits by both)."""
    if isinstance(rust, dict) and isinstance(ref, dict):
        if set(rust) != set(ref):
            d.add(where, f"keys {sorted(rust)} != {sorted(ref)}")
        for k in ref:
            if k in rust:
                compare_value(d, f"{where}.{k}", rust[k], ref[k])
        return
    if isinstance(rust, list) and isinstance(ref, list):
        if len(rust) != len(ref):
            d.add(where, f"{len(rust)} items != {len(ref)}")
            return
        for i, (a, b) in enumerate(zip(rust, ref)):
            compare_value(d, f"{where}[{i}]", a, b)
        return
    d.checked += 1
    if isinstance(rust, (int, float)) and isinstance(ref, (int, float)) and not isinstance(rust, bool):
        if not math.isclose(rust, ref, rel_tol=1e-9, abs_tol=0.0):
            d.add(where, f"mmauv {rust} != make_report.py {ref}")
    elif rust != ref:
        d.add(where, f"mmauv {short(rust)} != make_report.py {short(ref)}")


def compare_run(d, where, rust, ref, id_is_name=False):
    keys = ["id", "label", "name", "description", "vehicle", "assumed", "summary", "scenario_toml",
            "rows", "decimated", "columns"]
    for k in keys:
        if k not in rust:
            d.add(where, f"mmauv's run lacks `{k}`")
    for k in ["label", "name", "description", "scenario_toml", "rows", "decimated"]:
        d.equal(f"{where}.{k}", rust.get(k), ref.get(k))
    # A single run's id is its scenario's name (FORMAT.md); make_report.py takes the folder's
    # name, which is the same for mmauv's default out/<name>/.
    d.equal(f"{where}.id", rust.get("id"), ref.get("name") if id_is_name else ref.get("id"))
    compare_value(d, f"{where}.vehicle", rust.get("vehicle"), ref.get("vehicle"))
    # summary.json as the run wrote it: the same object, key order included.
    compare_value(d, f"{where}.summary", rust.get("summary"), ref.get("summary"))
    if list(rust.get("summary", {})) != list(ref.get("summary", {})):
        d.add(f"{where}.summary", "keys in another order than summary.json")
    # assumed: the Rust side knows what the user's scenario lacked (see the module's doc).
    extra = [k for k in rust.get("assumed", []) if k not in ref.get("assumed", [])]
    if any(k not in ("vehicle.length", "vehicle.diameter") for k in extra) or \
            any(k not in rust.get("assumed", []) for k in ref.get("assumed", [])):
        d.add(f"{where}.assumed", f"mmauv {rust.get('assumed')} vs make_report.py {ref.get('assumed')}")
    cols, ref_cols = rust.get("columns", {}), ref["columns"]
    if list(cols) != list(ref_cols):
        d.add(f"{where}.columns", f"names {list(cols)} != {list(ref_cols)}")
    for name, ref_values in ref_cols.items():
        values = cols.get(name)
        if values is None:
            continue
        if len(values) != len(ref_values):
            d.add(f"{where}.columns.{name}", f"{len(values)} rows != {len(ref_values)}")
            continue
        finite = [abs(v) for v in ref_values if v is not None]
        decimals = make_report.decimals_for(name, [v for v in ref_values if v is not None] or [0.0])
        # Both round the same double to d decimals, so they agree exactly, except where the
        # column's peak sits just below a power of ten: Python's log10 may round up to it and
        # give one decimal fewer (mmauv's is exact), a difference of at most half a unit.
        tol = 0.51 * 10.0 ** -decimals if finite else 0.0
        bad = 0
        for i, (a, b) in enumerate(zip(values, ref_values)):
            d.numbers += 1
            if a == b:
                d.exact += 1
            elif not same_number(a, b, tol):
                bad += 1
                if bad <= 3:
                    d.add(f"{where}.columns.{name}[{i}]", f"mmauv {a} != make_report.py {b}")
        d.checked += 1


def max_rows_for(run, folder):
    """The row limit that gives make_report.py the stride mmauv used."""
    dec = run.get("decimated")
    if not dec:
        return make_report.MAX_ROWS
    n, k = dec["rows_in"], dec["stride"]
    m = -(-(n - 1) // k) + 1
    # ceil((n - 1) / (m - 1)) must be k; it is unless k is large against n.
    if -(-(n - 1) // (m - 1)) != k:
        sys.exit(f"{folder}: no row limit gives make_report.py the stride {k} of {n} rows")
    return m


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("run", "campaign"):
        sys.exit(__doc__)
    kind, folder = sys.argv[1], sys.argv[2]
    rust = embedded(os.path.join(folder, "report.html"))
    d = Diff()
    if kind == "run":
        ref = make_report.run_data(folder, max_rows_for(rust["runs"][0], folder))
    else:
        limits = {max_rows_for(r, folder) for r in rust["runs"]} or {make_report.MAX_ROWS}
        if len(limits) != 1:
            sys.exit(f"{folder}: the kept runs were thinned differently: {limits}")
        ref = make_report.campaign_data(folder, limits.pop())
    ref = json.loads(make_report.to_json({"format": make_report.FORMAT, "version": make_report.VERSION,
                                           **ref}))
    for k in ["format", "version", "kind", "title", "subtitle", "overlay"]:
        d.equal(k, rust.get(k), ref.get(k))
    if not str(rust.get("generator", "")).startswith("mmauv "):
        d.add("generator", f"{rust.get('generator')!r} does not name mmauv")
    compare_value(d, "tables", rust.get("tables"), ref.get("tables"))
    compare_value(d, "images", rust.get("images"), ref.get("images"))
    runs, ref_runs = rust.get("runs", []), ref.get("runs", [])
    if len(runs) != len(ref_runs):
        d.add("runs", f"{len(runs)} != {len(ref_runs)}")
    for i, (a, b) in enumerate(zip(runs, ref_runs)):
        compare_run(d, f"runs[{i}]", a, b, id_is_name=kind == "run")
    label = f"{folder}/report.html ({kind}, {len(runs)} run(s))"
    if d.problems:
        print(f"FAIL {label}: {len(d.problems)} difference(s) from make_report.py")
        for p in d.problems[:40]:
            print("  " + p)
        sys.exit(1)
    print(f"ok   {label}: same as make_report.py, {d.checked} fields; {d.numbers} column numbers, "
          f"{d.exact} identical, the rest within rounding")


if __name__ == "__main__":
    main()
