#!/usr/bin/env python3
"""Compare two simulation CSVs (header t,x,y,theta,u,v,r,s,s_dot,w1,x_d,y_d,ex,ey,e1,e2,F,s_c,w1c,V3).

Usage: python3 validation/compare.py A.csv B.csv [--tol 1e-6]

Rows are matched by index; the t columns must be equal; the first twenty columns must be the same
in both files, and columns after them are compared where both files have them.  Empty fields mean "missing"; a column is
compared only on rows where both files have a value.  For every column prints the max |A - B|
and the row / time where it occurs.  Exit status 1 if max |dx| or max |dy| exceeds tol (or the
files are structurally incompatible), else 0.  Standard library only.
"""

import csv
import math
import sys


def read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise SystemExit("%s: empty file" % path)
    return rows[0], rows[1:]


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
    # The first twenty columns are the contract; extra columns after them are compared when both
    # files have them.
    common = [c for c in ha if c in hb]
    if ha[:20] != hb[:20]:
        print("headers differ:\n  A: %s\n  B: %s" % (",".join(ha), ",".join(hb)))
        return 1
    if len(ra) != len(rb):
        print("row counts differ: A %d, B %d (comparing the first %d)"
              % (len(ra), len(rb), min(len(ra), len(rb))))
        status = 1
    nrows = min(len(ra), len(rb))
    cols = common
    ia = {c: ha.index(c) for c in cols}
    ib = {c: hb.index(c) for c in cols}
    it = ha.index("t")

    # t must be equal row by row
    t_bad = 0
    for k in range(nrows):
        if num(ra[k][it]) != num(rb[k][ib["t"]]):
            if t_bad == 0:
                print("t differs first at row %d: A %s, B %s" % (k, ra[k][it], rb[k][ib["t"]]))
            t_bad += 1
    if t_bad:
        print("t differs on %d rows" % t_bad)
        status = 1

    print("%-7s %-24s %-8s %-12s %s" % ("column", "max|A-B|", "row", "t", "compared"))
    maxdiff = {}
    for j, name in enumerate(cols):
        worst = -1.0
        where = None
        count = 0
        nan_mismatch = 0
        for k in range(nrows):
            a = num(ra[k][ia[name]]) if ia[name] < len(ra[k]) else None
            b = num(rb[k][ib[name]]) if ib[name] < len(rb[k]) else None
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
            print("%-7s %-24s %-8s %-12s %d" % (name, "-", "-", "-", 0))
        else:
            print("%-7s %-24r %-8d %-12s %d%s" % (name, worst, where, ra[where][it], count,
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
