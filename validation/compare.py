#!/usr/bin/env python3
"""Compare two simulation CSVs column by column, by name.

Usage: python3 validation/compare.py A.csv B.csv [--tol 1e-6]

Both files must have the 19 columns common to every controller,
    t,x,y,theta,u,v,r,s,s_dot,w1,x_d,y_d,ex,ey,e1,e2,F,s_c,w1c
(in any order; mmauv writes them first), each once.  Every further column that both files have
(a controller's own signals such as V3, F_cmd, w1d, or at_stop) is compared too; a column that
only one file has is listed and skipped.  Rows are matched by index and the t columns must be
equal.  Empty fields mean "missing" (e.g. s_c of an open-loop run, e1/e2 where one side leaves
them empty): a column is compared only on rows where both files have a value.  For every
compared column prints the max |A - B| and the row / time where it occurs.  Exit status 1 if
max |dx| or max |dy| exceeds tol (or the files are structurally incompatible), else 0.
Standard library only.
"""

import csv
import math
import sys

COMMON = ("t", "x", "y", "theta", "u", "v", "r", "s", "s_dot", "w1", "x_d", "y_d", "ex", "ey",
          "e1", "e2", "F", "s_c", "w1c")


def read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise SystemExit("%s: empty file" % path)
    return [c.strip() for c in rows[0]], rows[1:]


def num(s):
    s = s.strip()
    return None if s == "" else float(s)


def main(argv):
    args = list(argv[1:])
    tol = 1e-6
    if "--tol" in args:
        i = args.index("--tol")
        tol = float(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    ha, ra = read(args[0])
    hb, rb = read(args[1])
    status = 0

    # structure: the common columns in both files, no duplicate names
    for label, h in (("A", ha), ("B", hb)):
        dup = sorted({c for c in h if h.count(c) > 1})
        missing = [c for c in COMMON if c not in h]
        if dup or missing:
            print("%s: header %s%s%s" % (label, ",".join(h),
                                         "\n  missing common column(s): %s" % ",".join(missing)
                                         if missing else "",
                                         "\n  duplicate column(s): %s" % ",".join(dup)
                                         if dup else ""))
            return 1
    cols = list(COMMON) + [c for c in ha if c in hb and c not in COMMON]
    only_a = [c for c in ha if c not in hb]
    only_b = [c for c in hb if c not in ha]
    if only_a or only_b:
        print("not compared (in one file only): A %s; B %s"
              % (",".join(only_a) or "-", ",".join(only_b) or "-"))
    if len(ra) != len(rb):
        print("row counts differ: A %d, B %d (comparing the first %d)"
              % (len(ra), len(rb), min(len(ra), len(rb))))
        status = 1
    nrows = min(len(ra), len(rb))
    ia = {c: ha.index(c) for c in cols}
    ib = {c: hb.index(c) for c in cols}

    def cell(rows, k, j):
        return num(rows[k][j]) if j < len(rows[k]) else None

    # t must agree row by row, to rounding: mmauv writes each time stamp as the decimal of
    # `step index * h` that the user expects (0.3, not 0.30000000000000004); an implementation
    # that writes the double k * h differs from it in the last bits.
    t_bad = 0
    for k in range(nrows):
        ta, tb = cell(ra, k, ia["t"]), cell(rb, k, ib["t"])
        if ta is None or tb is None or abs(ta - tb) > 1e-9 * max(1.0, abs(ta)):
            if t_bad == 0:
                print("t differs first at row %d: A %s, B %s"
                      % (k, cell(ra, k, ia["t"]), cell(rb, k, ib["t"])))
            t_bad += 1
    if t_bad:
        print("t differs on %d rows" % t_bad)
        status = 1

    print("%-9s %-24s %-8s %-12s %s" % ("column", "max|A-B|", "row", "t", "compared"))
    maxdiff = {}
    for name in cols:
        worst = -1.0
        where = None
        count = 0
        nan_mismatch = 0
        for k in range(nrows):
            a = cell(ra, k, ia[name])
            b = cell(rb, k, ib[name])
            if a is None or b is None:
                continue
            count += 1
            if math.isnan(a) or math.isnan(b):
                if not (math.isnan(a) and math.isnan(b)):
                    nan_mismatch += 1
                    d = math.inf
                else:
                    continue
            else:
                d = abs(a - b)
            if d > worst:
                worst = d
                where = k
        maxdiff[name] = worst if count else None
        if count == 0:
            print("%-9s %-24s %-8s %-12s %d" % (name, "-", "-", "-", 0))
        else:
            print("%-9s %-24r %-8d %-12s %d%s" % (name, worst, where, ra[where][ia["t"]], count,
                                                  "  (NaN mismatch on %d rows)" % nan_mismatch
                                                  if nan_mismatch else ""))

    for name in ("x", "y"):
        d = maxdiff.get(name)
        if d is None:
            print("column %s: nothing compared" % name)
            status = 1
        elif not d <= tol:
            print("FAIL: max |d%s| = %r > tol %g" % (name, d, tol))
            status = 1
    if status == 0:
        print("OK: max |dx| = %r, max |dy| = %r <= tol %g" % (maxdiff["x"], maxdiff["y"], tol))
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
