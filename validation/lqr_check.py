#!/usr/bin/env python3
"""Checks mmauv's LQR designs against scipy.

Reads the JSON of `cargo run --release --example lqr_design` (the discretised model A, B, the
weights Q, R, and mmauv-core's Riccati solution P and gain K at a few operating points), solves
the same discrete-time algebraic Riccati equation with scipy.linalg.solve_discrete_are, forms
K = (R + B^T P B)^-1 B^T P A, and compares both, entry by entry, relative to the largest entry of
each matrix. It also checks that A - B K is stable (spectral radius < 1).

Usage: validation/lqr_check.py LQR.json [--pin]
  --pin prints scipy's K of the first case as a Rust array, for the regress test in
  crates/mmauv-core/src/control/lqr.rs.
Exit status 1 when any case differs by more than 1e-8 (relative).
"""
import json
import sys

import numpy as np
import scipy
from scipy.linalg import solve_discrete_are

TOL = 1e-8


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    cases = json.load(open(sys.argv[1]))
    worst = 0.0
    for c in cases:
        A, B, Q, R = (np.array(c[k], dtype=float) for k in "ABQR")
        P = solve_discrete_are(A, B, Q, R)
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        dP = np.max(np.abs(P - np.array(c["P"]))) / np.max(np.abs(P))
        dK = np.max(np.abs(K - np.array(c["K"]))) / np.max(np.abs(K))
        rho = max(abs(np.linalg.eigvals(A - B @ np.array(c["K"]))))
        worst = max(worst, dP, dK)
        print(f"{c['case']:<30} chi {c['chi']:+.4f} rad, V {c['speed']:.4f} m/s: "
              f"|P - P_scipy| {dP:.1e}, |K - K_scipy| {dK:.1e} (relative), "
              f"spectral radius of A - B K {rho:.6f}, {c.get('steps', '?')} doubling steps")
        if rho >= 1.0:
            print("  closed loop not stable")
            return 1
    print(f"scipy {scipy.__version__}: largest relative difference {worst:.1e} (tolerance {TOL:.0e})")
    if "--pin" in sys.argv:
        c = cases[0]
        A, B, Q, R = (np.array(c[k], dtype=float) for k in "ABQR")
        P = solve_discrete_are(A, B, Q, R)
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        rows = ",\n".join("    [" + ", ".join(repr(float(v)) for v in row) + "]" for row in K)
        print("const SCIPY_K: [[f64; NX]; NU] = [\n" + rows + ",\n];")
    return 0 if worst <= TOL else 1


if __name__ == "__main__":
    sys.exit(main())
