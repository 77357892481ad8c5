#!/usr/bin/env python3
"""First-principles equations of the vertical-plane vehicle with an internal moving mass.

    "Tracking Control of Autonomous Underwater Vehicles with Internal Moving Mass", Section 1:
    a neutrally buoyant rigid hull with diagonal (added) mass, a point mass m sliding in a
    smooth slot along the body x axis, a rear thruster and a servo acting on the mass.

This script derives the equations of motion by Lagrange's equations in the generalised
coordinates (x, y, theta, s), writes them in body velocities (u, v, r, s_dot), and checks them
against the paper's eqs. (2), (4), (19). It also checks the energy balance, the static balance
of the mass against the hydrostatic restoring moment, a plain-Python transcription of the
derived equations, and validation/independent.py's two plant models against the sympy
expressions. The write-up is docs/model.md §11.

Usage
    python3 validation/derive_rigid_body.py          (sympy; about 15-30 s on 2 cores)

Exit status 0 if every check passes, 1 otherwise. Every check prints one line.

Notation (the paper's): inertial frame Oxy with y up (gravity along -y), theta nose-up positive,
R(theta) = [[cos, -sin], [sin, cos]] body-to-inertial, body velocities u (surge), v (heave),
r (pitch rate), s the offset of the mass along body x from the centre of buoyancy (CB).

Model assumptions (docs/model.md §11.1):
  * Hull kinetic energy 1/2 (m11 - m) u^2 + 1/2 (m22 - m) v^2 + 1/2 m33 r^2 (rigid hull plus
    added mass, diagonal in body axes; m11 and m22 include the point mass m, m33 excludes it,
    as in the paper's Section 1). The hull's centre of gravity may sit a distance bg below
    the CB (body point (0, -bg)); its inertial coupling (m_h bg u r-type terms) is neglected:
    it enters through the restoring moment only.
  * Point mass m at body point (s, 0).
  * Neutral buoyancy: buoyancy (m_h + m) g up at the CB, hull weight m_h g at (0, -bg),
    point-mass weight m g at (s, 0).
  * Generalised forces: thrust F along body x at the CB; damping d_u, d_v, d_r opposing u, v, r
    (body frame; for the transcription d_u = (X_u + X_uu |u_r|) u_r etc. with u_r, v_r the
    velocity relative to an optional water current); disturbances tau = [tau1, tau2, tau3] in
    body axes; the servo pushes the mass with force -w1 along the slot and the hull with the
    reaction +w1 (so eq. (19) of the paper reads s_ddot = s r^2 - w1/m).
"""

import math
import os
import random
import sys
import time

import sympy as sp

HERE = os.path.dirname(os.path.abspath(__file__))
T0 = time.perf_counter()
FAILED = []


def check(name, ok, detail=""):
    print("  [%s] %s%s" % ("ok" if ok else "FAIL", name, (": " + detail) if detail else ""))
    if not ok:
        FAILED.append(name)


def is_zero(expr):
    """Exact symbolic zero test (expand + trigsimp, then simplify as a last resort)."""
    e = sp.expand(expr)
    if e == 0:
        return True
    e = sp.trigsimp(e)
    if e == 0:
        return True
    return sp.simplify(e) == 0


def show(label, expr):
    print("    %s = %s" % (label, sp.sstr(expr)))


# ----------------------------------------------------------------------------------------------
# 1. Lagrangian in generalised coordinates (x, y, theta, s)
# ----------------------------------------------------------------------------------------------
print("1. Lagrangian in (x, y, theta, s)")

t = sp.Symbol("t", real=True)
xf, yf, thf, sf = (sp.Function(n, real=True)(t) for n in ("x", "y", "theta", "s"))
q = [xf, yf, thf, sf]
qd = [sp.diff(c, t) for c in q]
qdd = [sp.diff(c, t, 2) for c in q]

m11, m22, m33, m, mh, bg, g = sp.symbols("m11 m22 m33 m m_h bg g", positive=True)
F, w1, tau1, tau2, tau3 = sp.symbols("F w1 tau1 tau2 tau3", real=True)
d_u, d_v, d_r = sp.symbols("d_u d_v d_r", real=True)   # damping forces/moment (oppose u, v, r)

c_, s_ = sp.cos(thf), sp.sin(thf)
Rm = sp.Matrix([[c_, -s_], [s_, c_]])

# body velocities from the generalised velocities: nu = R^T q_dot, r = theta_dot   (eq. (1))
nu_b = Rm.T * sp.Matrix([qd[0], qd[1]])
u_b, v_b, r_b = nu_b[0], nu_b[1], qd[2]

# hull (rigid body + added mass, diagonal in body axes; point mass excluded from m11, m22)
T_hull = (sp.Rational(1, 2) * (m11 - m) * u_b ** 2 + sp.Rational(1, 2) * (m22 - m) * v_b ** 2
          + sp.Rational(1, 2) * m33 * r_b ** 2)
# point mass at body (s, 0): inertial position q + R [s, 0]^T, velocity by differentiation
P_mass = sp.Matrix([xf, yf]) + Rm * sp.Matrix([sf, 0])
V_mass = sp.diff(P_mass, t)
T_mass = sp.Rational(1, 2) * m * (V_mass.T * V_mass)[0]
T_kin = T_hull + T_mass
# potential: buoyancy (m_h + m) g at the CB, hull weight at body (0, -bg), mass weight at (s, 0)
P_G = sp.Matrix([xf, yf]) + Rm * sp.Matrix([0, -bg])
V_pot = -(mh + m) * g * yf + mh * g * P_G[1] + m * g * P_mass[1]
L = T_kin - V_pot
print("    T = 1/2 (m11 - m) u^2 + 1/2 (m22 - m) v^2 + 1/2 m33 r^2 + 1/2 m |d/dt(q + R [s, 0])|^2")
show("V (y cancels: neutral buoyancy)", sp.simplify(V_pot))
check("potential energy is V = -m_h g bg cos(theta) + m g s sin(theta)",
      is_zero(V_pot - (-mh * g * bg * sp.cos(thf) + m * g * sf * sp.sin(thf))))

# generalised forces by virtual work
def gen_force(f_inertial, point):
    return [sp.expand((f_inertial.T * sp.diff(point, qj))[0]) for qj in q]


f_cb = Rm * sp.Matrix([F + tau1 - d_u, tau2 - d_v])          # at the CB, body components
Q_cb = gen_force(f_cb, sp.Matrix([xf, yf]))
Q_mom = [0, 0, tau3 - d_r, 0]                                # pure moment on the hull
Q_on_mass = gen_force(Rm * sp.Matrix([-w1, 0]), P_mass)      # servo force on the mass
s0 = sp.Symbol("s0", real=True)                              # hull material point under the mass
P_hull_pt = sp.Matrix([xf, yf]) + Rm * sp.Matrix([s0, 0])
Q_on_hull = [e.subs(s0, sf) for e in gen_force(Rm * sp.Matrix([w1, 0]), P_hull_pt)]
Q = [sp.simplify(Q_cb[j] + Q_mom[j] + Q_on_mass[j] + Q_on_hull[j]) for j in range(4)]
print("    generalised forces Q_x, Q_y, Q_theta, Q_s:")
for name, e in zip(("Q_x", "Q_y", "Q_theta", "Q_s"), Q):
    show("      " + name, e)
check("servo pair does work -w1 s_dot only (Q_s = -w1, no servo term in Q_x, Q_y, Q_theta)",
      is_zero(Q[3] + w1) and all(is_zero(sp.diff(Q[j], w1)) for j in range(3)))

# Lagrange's equations  d/dt dL/dq_dot - dL/dq - Q = 0
EL = [sp.diff(sp.diff(L, qd[j]), t) - sp.diff(L, q[j]) - Q[j] for j in range(4)]

# ----------------------------------------------------------------------------------------------
# 2. Body-velocity form
# ----------------------------------------------------------------------------------------------
print("2. Equations in body velocities (u_dot, v_dot, r_dot, s_ddot)")

th, s, u, v, r, sdot = sp.symbols("theta s u v r s_dot", real=True)
ud, vd, rd, sdd = sp.symbols("u_dot v_dot r_dot s_ddot", real=True)
c, sn = sp.cos(th), sp.sin(th)
# x_dot = c u - sn v, y_dot = sn u + c v and their derivatives
xdot_b = c * u - sn * v
ydot_b = sn * u + c * v
xddot_b = c * ud - sn * vd - (sn * u + c * v) * r
yddot_b = sn * ud + c * vd + (c * u - sn * v) * r
to_body = [(qdd[0], xddot_b), (qdd[1], yddot_b), (qdd[2], rd), (qdd[3], sdd),
           (qd[0], xdot_b), (qd[1], ydot_b), (qd[2], r), (qd[3], sdot),
           (thf, th), (sf, s)]


def body(expr):
    for a, b in to_body:
        expr = expr.subs(a, b)
    return sp.expand(expr)


E_b = [body(e) for e in EL]
# body rows: surge/heave = R^T [E_x, E_y]; pitch = E_theta; slot = E_s
rows = [sp.expand(sp.trigsimp(c * E_b[0] + sn * E_b[1])),
        sp.expand(sp.trigsimp(-sn * E_b[0] + c * E_b[1])),
        sp.expand(sp.trigsimp(E_b[2])),
        sp.expand(sp.trigsimp(E_b[3]))]
acc = [ud, vd, rd, sdd]
Mmat = sp.Matrix(4, 4, lambda i, j: sp.simplify(sp.diff(rows[i], acc[j])))
rhs = sp.Matrix([sp.simplify(-rows[i].subs({a_: 0 for a_ in acc})) for i in range(4)])
check("rows are linear in the accelerations (row = M acc - rhs exactly)",
      all(is_zero(rows[i] - (sum(Mmat[i, j] * acc[j] for j in range(4)) - rhs[i]))
          for i in range(4)))
print("    mass matrix M (rows surge, heave, pitch, slot; columns u_dot, v_dot, r_dot, s_ddot):")
for i in range(4):
    print("      [%s]" % ", ".join(sp.sstr(Mmat[i, j]) for j in range(4)))
print("    right-hand side:")
for name, e in zip(("surge", "heave", "pitch", "slot"), rhs):
    show("      " + name, sp.collect(e, [m, g]))
check("mass matrix is symmetric", all(is_zero(Mmat[i, j] - Mmat[j, i])
                                      for i in range(4) for j in range(4)))
det = sp.factor(Mmat.det())
show("det M", det)
check("det M = m (m11 - m) (m22 m33 + m s^2 (m22 - m))",
      is_zero(det - m * (m11 - m) * (m22 * m33 + m * s ** 2 * (m22 - m))))
# positive definiteness: M is block diagonal in (u, s) and (v, r) after a permutation
perm = [0, 3, 1, 2]
Mp = sp.Matrix(4, 4, lambda i, j: Mmat[perm[i], perm[j]])
minors = [sp.factor(Mp[:k, :k].det()) for k in range(1, 5)]
print("    leading principal minors in the order (u, s, v, r): %s" % [sp.sstr(x_) for x_ in minors])
check("minors are m11, m (m11 - m), m (m11 - m) m22, m (m11 - m)(m22 m33 + m s^2 (m22 - m))",
      is_zero(minors[0] - m11) and is_zero(minors[1] - m * (m11 - m))
      and is_zero(minors[2] - m * (m11 - m) * m22) and is_zero(minors[3] - det))
print("    => M > 0 for every s  <=>  m > 0, m11 > m, m22 >= m, m33 > 0 "
      "(m22 = m still gives m22 m33 > 0); for a given s: m11 > m and m22 m33 + m s^2 (m22 - m) > 0")
check("(u, s) block decouples from the (v, r) block (M[u or s][v or r] = 0)",
      all(is_zero(Mmat[i, j]) for i in (0, 3) for j in (1, 2)))

# ----------------------------------------------------------------------------------------------
# 3. Comparison with the paper's eqs. (2), (4), (19)
# ----------------------------------------------------------------------------------------------
print("3. Comparison with the paper's eqs. (2), (4), (19)")
w2 = -m * (2 * sdot * r + s * rd)                                   # eq. (4), second row
w3 = s * (-m * g * c - m * vd - m * u * r + w2)                     # eq. (4), third row
w1_hull = -m * (sdd - s * r ** 2)                                   # eq. (4), first row
restoring = -mh * g * bg * sn
paper_surge = m11 * ud - (m22 * v * r - d_u + F + w1_hull + tau1)
paper_heave = m22 * vd - (-m11 * u * r - d_v + w2 + tau2)
paper_pitch = m33 * rd - ((m11 - m22) * u * v - d_r + w3 + tau3 + restoring)
check("heave row == eq. (2) row 2 with w2 of eq. (4)", is_zero(rows[1] - paper_heave))
check("pitch row == eq. (2) row 3 with w3 of eq. (4) + restoring moment -m_h g bg sin(theta)",
      is_zero(rows[2] - paper_pitch))
check("surge row == eq. (2) row 1 with w1_hull = -m (s_ddot - s r^2) (eq. (4) row 1)",
      is_zero(rows[0] - paper_surge))
sdd_law = sp.solve(rows[3], sdd)
ok = len(sdd_law) == 1
sdd_law = sp.expand(sdd_law[0]) if ok else sp.nan
show("slot row solved", sdd_law)
claimed = s * r ** 2 - w1 / m - (ud - v * r) - g * sn
check("slot law is exactly s_ddot = s r^2 - w1/m - (u_dot - v r) - g sin(theta)",
      ok and is_zero(sdd_law - claimed))
paper_19 = s * r ** 2 - w1 / m
omitted = sp.expand(sdd_law - paper_19)
show("first principles - eq. (19)", omitted)
check("eq. (19) omits exactly -(u_dot - v r) (hull acceleration along the slot) and -g sin(theta)"
      " (weight along the slot)", is_zero(omitted - (-(ud - v * r) - g * sn)))
# with the true slot law, the interaction force of eq. (4) row 1 is not the servo force
w1_hull_true = sp.expand(w1_hull.subs(sdd, sdd_law))
show("w1_hull along the first-principles slot law", w1_hull_true)
check("w1_hull = w1 + m (u_dot - v r) + m g sin(theta) (equals the servo force w1 only when "
      "u_dot - v r + g sin(theta) = 0)",
      is_zero(w1_hull_true - (w1 + m * (ud - v * r) + m * g * sn)))
# surge of the hull alone (eliminate s_ddot): (m11 - m) u_dot = ...
surge_hull = sp.expand(rows[0] - rows[3])
check("surge minus slot row: (m11 - m) u_dot = (m22 - m) v r - d_u + F + tau1 + w1 + m g sin(theta)",
      is_zero(surge_hull - ((m11 - m) * ud - ((m22 - m) * v * r - d_u + F + tau1 + w1
                                              + m * g * sn))))
# the paper's own eq. (3) has the hull acceleration nu_dot and the mass's weight G_m in it
print("    (eq. (3) of the paper, m[nu_dot + S(1)(nu + xi + S(1) xi r + 2 xi_dot) r + xi_ddot]"
      " = -tau + G_m, contains nu_dot and G_m = [-m g sin(theta), -m g cos(theta)]: its first"
      " row is the slot law above; eq. (19) drops both)")
xi_acc_1 = ud - v * r - s * r ** 2 + sdd        # first row of eq. (3)'s bracket, body x
check("eq. (3) row 1 with tau_1 = w1 (servo on the mass -w1): m(u_dot - v r - s r^2 + s_ddot)"
      " = -w1 - m g sin(theta) is the derived slot row",
      is_zero(rows[3] - (m * xi_acc_1 + w1 + m * g * sn)))

# ----------------------------------------------------------------------------------------------
# 4. Energy balance
# ----------------------------------------------------------------------------------------------
print("4. Energy balance")
T_b = sp.expand(sp.trigsimp(body(T_kin)))
V_b = body(V_pot)
E = T_b + V_b
show("T (body velocities)", sp.collect(T_b, [m, m11, m22, m33]))
T_expect = (sp.Rational(1, 2) * m11 * u ** 2 + m * u * sdot + sp.Rational(1, 2) * m * sdot ** 2
            + sp.Rational(1, 2) * m22 * v ** 2 + m * s * v * r
            + sp.Rational(1, 2) * (m33 + m * s ** 2) * r ** 2)
check("T = 1/2 [u v r s_dot] M [u v r s_dot]^T (the quadratic form of the mass matrix)",
      is_zero(T_b - (sp.Matrix([u, v, r, sdot]).T * Mmat * sp.Matrix([u, v, r, sdot]))[0] / 2)
      and is_zero(T_b - T_expect))


def rate(expr, accels):
    """d/dt of a function of (theta, s, u, v, r, s_dot) given the accelerations."""
    a_u, a_v, a_r, a_s = accels
    return (sp.diff(expr, th) * r + sp.diff(expr, s) * sdot + sp.diff(expr, u) * a_u
            + sp.diff(expr, v) * a_v + sp.diff(expr, r) * a_r + sp.diff(expr, sdot) * a_s)


P_in = F * u - (d_u * u + d_v * v + d_r * r) - w1 * sdot + tau1 * u + tau2 * v + tau3 * r
# power of the generalised forces, sum q_dot_j Q_j, in body velocities
P_Q = sp.expand(sp.trigsimp(body(sum(qd[j] * Q[j] for j in range(4)))))
check("power of the generalised forces = F u - (d_u u + d_v v + d_r r) - w1 s_dot + tau . nu",
      is_zero(P_Q - P_in))
# identity (any accelerations): dE/dt - P = u*surge + v*heave + r*pitch + s_dot*slot
ident = rate(E, acc) - P_in - (u * rows[0] + v * rows[1] + r * rows[2] + sdot * rows[3])
check("identity dE/dt - P_in = u surge + v heave + r pitch + s_dot slot (rows = 0 on solutions)",
      is_zero(ident))
sol = Mmat.LUsolve(rhs)
sol = [sp.simplify(e) for e in sol]
bal = rate(E, sol) - P_in
check("along the derived equations dE/dt = F u - (d_u u + d_v v + d_r r) - w1 s_dot + tau . nu"
      " exactly", is_zero(sp.together(bal)))

# the paper's model: eq. (2) with w1 the servo state, eq. (4) w2, w3, eq. (19)
Ahp = sp.Matrix([[m22, m * s], [m * s, m33 + m * s ** 2]])
rhs_hp = sp.Matrix([-m11 * u * r - d_v - 2 * m * sdot * r + tau2,
                    (m11 - m22) * u * v - d_r - m * s * (g * c + u * r + 2 * sdot * r) + tau3
                    + restoring])
vr_p = Ahp.LUsolve(rhs_hp)
acc_paper = [(m22 * v * r - d_u + F + w1 + tau1) / m11, vr_p[0], vr_p[1], s * r ** 2 - w1 / m]
off = {F: 0, w1: 0, tau1: 0, tau2: 0, tau3: 0, d_u: 0, d_v: 0, d_r: 0}
# E_R: the energy without the surge-slot cross term m u s_dot (the paper's eqs. (2) and (19)
# treat surge and slot as if their kinetic energies were separate)
E_R = E - m * u * sdot
claimed_rate = -m * sdot * v * r - m * s * u * r ** 2 + m * g * sdot * sn
rate_R = sp.together(rate(E_R, acc_paper).subs(off))
show("paper model, inputs off, no damping: d/dt E_R", sp.simplify(rate_R))
check("d/dt [E - m u s_dot] along the paper's model (inputs off, no damping) = "
      "-m s_dot v r - m s u r^2 + m g s_dot sin(theta)", is_zero(rate_R - claimed_rate))
rate_R_full = sp.together(rate(E_R, acc_paper) - P_in)
show("paper model, all inputs: d/dt E_R - P_in", sp.simplify(rate_R_full))
check("... with all inputs on: d/dt E_R = P_in + w1 u + (-m s_dot v r - m s u r^2 + m g s_dot "
      "sin(theta))", is_zero(rate_R_full - (w1 * u + claimed_rate)))
rate_true = sp.simplify(sp.together(rate(E, acc_paper).subs(off)))
show("paper model, inputs off, no damping: d/dt E (the mechanical energy T + V)", rate_true)
expect_true = m * (m22 - m11) / m11 * sdot * v * r + m * g * sdot * sn
check("d/dt (T + V) along the paper's model, inputs off = m (m22 - m11)/m11 s_dot v r + "
      "m g s_dot sin(theta)", is_zero(rate_true - expect_true))
spur = sp.simplify(sp.together(rate(E, acc_paper) - P_in))
show("paper model, all inputs: d/dt (T + V) - P_in (power created)", spur)
expect_spur = (m / m11 * sdot * (m22 * v * r - d_u + F + w1 + tau1) - m * sdot * v * r
               + m * g * sdot * sn)
check("... = (m/m11) s_dot (m22 v r - d_u + F + w1 + tau1) - m s_dot v r + m g s_dot sin(theta)"
      " = m s_dot (u_dot - v r + g sin(theta)) with u_dot of eq. (2): the power of the force that"
      " eq. (19) leaves out, over the slot velocity",
      is_zero(spur - expect_spur)
      and is_zero(spur - m * sdot * (acc_paper[0] - v * r + g * sn)))
# nonzero: evaluate at a state
st0 = {th: 0.3, s: -0.05, u: 0.5, v: 0.2, r: 0.4, sdot: 0.02, m: 1.0, m11: 215.0,
       m22: 265.0, g: 9.81}
val_R = float(claimed_rate.subs(st0))
val_T = float(expect_true.subs(st0))
val_R0 = float(claimed_rate.subs({**st0, sdot: 0.0}))
print("    at theta=0.3, s=-0.05, u=0.5, v=0.2, r=0.4, s_dot=0.02 (m=1, m11=215, m22=265): "
      "d/dt E_R = %.6g W, d/dt (T+V) = %.6g W; with s_dot = 0: d/dt E_R = %.6g W > 0"
      % (val_R, val_T, val_R0))
check("the paper's model is not passive (energy rates nonzero with no input)",
      val_R != 0.0 and val_T != 0.0 and val_R0 > 0.0)

# ----------------------------------------------------------------------------------------------
# 5. Static balance (mass held by the servo in a hull at rest)
# ----------------------------------------------------------------------------------------------
print("5. Static balance: hull at rest, pitched by theta, mass held at s")
rest = {u: 0, v: 0, r: 0, sdot: 0, ud: 0, vd: 0, rd: 0, sdd: 0, F: 0, tau1: 0, tau2: 0,
        tau3: 0, d_u: 0, d_v: 0, d_r: 0}
st_rows = [sp.simplify(e.subs(rest)) for e in rows]
for name, e in zip(("surge", "heave", "pitch", "slot"), st_rows):
    show("      " + name + " residual", e)
s_eq = sp.solve(st_rows[2], s)
check("pitch balance: s = -(m_h bg / m) tan(theta)",
      len(s_eq) == 1 and is_zero(s_eq[0] + mh * bg / m * sp.tan(th)))
w1_eq = sp.solve(st_rows[3], w1)
check("slot balance: the servo holds w1 = -m g sin(theta); surge and heave then balance",
      len(w1_eq) == 1 and is_zero(w1_eq[0] + m * g * sn)
      and is_zero(st_rows[0].subs(w1, w1_eq[0])) and is_zero(st_rows[1]))
lsym = sp.Symbol("l", positive=True)
th_max = sp.atan(m * lsym / (2 * mh * bg))
show("largest |theta| with |s| <= l/2", th_max)
ex = {m: 1.0, lsym: 0.2, mh: 180.0, bg: 0.01}
print("    example m = 1 kg, l = 0.2 m, m_h = 180 kg, bg = 0.01 m: |theta| <= %.6f rad = %.4f deg;"
      " holding force there m g sin = %.4f N"
      % (float(th_max.subs(ex)), math.degrees(float(th_max.subs(ex))),
         9.81 * math.sin(float(th_max.subs(ex)))))
check("worked example: atan(0.2 / 3.6) = 0.05549 rad",
      abs(float(th_max.subs(ex)) - math.atan(0.2 / 3.6)) < 1e-15
      and abs(float(th_max.subs(ex)) - 0.0554985) < 1e-6)

# ----------------------------------------------------------------------------------------------
# 6. Plain-Python transcription (the 9-state model) vs the sympy expressions
# ----------------------------------------------------------------------------------------------
print("6. Plain-Python transcription vs sympy, and validation/independent.py vs both")


def rigid_body_rhs(p, X, F_, w1c, tau, vc=(0.0, 0.0)):
    """d/dt [x, y, theta, u, v, r, s, s_dot, w1] of the first-principles model.

    p: m11 m22 m33 x_u x_uu y_v y_vv n_r n_rr g mass lag hull_mass bg; F_ thrust, w1c servo
    command (T w1_dot + w1 = w1c), tau = (tau1, tau2, tau3) body frame, vc inertial current
    (the damping acts on the velocity relative to the water)."""
    x_, y_, th_, u_, v_, r_, s__, sd_, w1_ = X
    cc, ss = math.cos(th_), math.sin(th_)
    mm = p["mass"]
    ur = u_ - (cc * vc[0] + ss * vc[1])
    vr = v_ - (-ss * vc[0] + cc * vc[1])
    du = (p["x_u"] + p["x_uu"] * abs(ur)) * ur
    dv = (p["y_v"] + p["y_vv"] * abs(vr)) * vr
    dr = (p["n_r"] + p["n_rr"] * abs(r_)) * r_
    # (u, s) block: hull surge alone, then the slot
    u_dot = (((p["m22"] - mm) * v_ * r_ - du + F_ + tau[0] + w1_ + mm * p["g"] * ss)
             / (p["m11"] - mm))
    s_ddot = s__ * r_ * r_ - w1_ / mm - (u_dot - v_ * r_) - p["g"] * ss
    # (v, r) block
    a11, a12, a22 = p["m22"], mm * s__, p["m33"] + mm * s__ * s__
    b1 = -p["m11"] * u_ * r_ - dv - 2.0 * mm * sd_ * r_ + tau[1]
    b2 = ((p["m11"] - p["m22"]) * u_ * v_ - dr
          - mm * s__ * (p["g"] * cc + u_ * r_ + 2.0 * sd_ * r_)
          - p["hull_mass"] * p["g"] * p["bg"] * ss + tau[2])
    dt = a11 * a22 - a12 * a12
    v_dot = (a22 * b1 - a12 * b2) / dt
    r_dot = (a11 * b2 - a12 * b1) / dt
    return [cc * u_ - ss * v_, ss * u_ + cc * v_, r_, u_dot, v_dot, r_dot, sd_, s_ddot,
            (w1c - w1_) / p["lag"]]


X_u, X_uu, Y_v, Y_vv, N_r, N_rr, cx, cy = sp.symbols("X_u X_uu Y_v Y_vv N_r N_rr c_x c_y",
                                                     real=True)
u_rel = u - (c * cx + sn * cy)
v_rel = v - (-sn * cx + c * cy)
damp = {d_u: (X_u + X_uu * sp.Abs(u_rel)) * u_rel, d_v: (Y_v + Y_vv * sp.Abs(v_rel)) * v_rel,
        d_r: (N_r + N_rr * sp.Abs(r)) * r}
args = (th, s, u, v, r, sdot, w1, F, tau1, tau2, tau3, cx, cy,
        m11, m22, m33, m, mh, bg, g, X_u, X_uu, Y_v, Y_vv, N_r, N_rr)
f_rigid = sp.lambdify(args, [e.subs(damp) for e in sol], "math")
f_paper = sp.lambdify(args, [e.subs(damp) for e in acc_paper], "math")

sys.path.insert(0, HERE)
try:
    import independent as ind
except Exception as exc:   # pragma: no cover
    ind = None
    check("import validation/independent.py", False, repr(exc))

rnd = random.Random(20240611)
worst_t = worst_ir = worst_ip = worst_kin = 0.0
n_states = 300
for k in range(n_states):
    p = {"m11": rnd.uniform(100, 400), "m22": rnd.uniform(100, 400), "m33": rnd.uniform(20, 150),
         "x_u": rnd.uniform(0, 100), "x_uu": rnd.uniform(0, 200), "y_v": rnd.uniform(0, 200),
         "y_vv": rnd.uniform(0, 300), "n_r": rnd.uniform(0, 100), "n_rr": rnd.uniform(0, 200),
         "g": 9.81, "mass": rnd.uniform(0.2, 5.0), "lag": rnd.uniform(0.05, 0.5),
         "slot_length": 0.2, "hull_mass": rnd.uniform(0, 300) if k % 3 else 0.0,
         "bg": rnd.uniform(-0.05, 0.05) if k % 3 else 0.0}
    X = [rnd.uniform(-5, 5), rnd.uniform(-5, 5), rnd.uniform(-3, 3), rnd.uniform(-1, 1),
         rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-0.3, 0.3), rnd.uniform(-0.5, 0.5),
         rnd.uniform(-10, 10)]
    Fk, w1ck = rnd.uniform(0, 500), rnd.uniform(-10, 10)
    tau = [rnd.uniform(-2, 2) for _ in range(3)]
    vc = (rnd.uniform(-0.5, 0.5), rnd.uniform(-0.5, 0.5)) if k % 2 else (0.0, 0.0)
    vals = (X[2], X[6], X[3], X[4], X[5], X[7], X[8], Fk, tau[0], tau[1], tau[2], vc[0], vc[1],
            p["m11"], p["m22"], p["m33"], p["mass"], p["hull_mass"], p["bg"], p["g"],
            p["x_u"], p["x_uu"], p["y_v"], p["y_vv"], p["n_r"], p["n_rr"])
    ref_r = f_rigid(*vals)
    ref_p = f_paper(*vals)
    mine = rigid_body_rhs(p, X, Fk, w1ck, tau, vc)
    # accelerations u_dot, v_dot, r_dot, s_ddot are entries 3, 4, 5, 7
    for a, b in zip([mine[3], mine[4], mine[5], mine[7]], ref_r):
        worst_t = max(worst_t, abs(a - b) / max(1.0, abs(b)))
    kin = [math.cos(X[2]) * X[3] - math.sin(X[2]) * X[4],
           math.sin(X[2]) * X[3] + math.cos(X[2]) * X[4], X[5], X[7], (w1ck - X[8]) / p["lag"]]
    worst_kin = max(worst_kin, max(abs(a - b) for a, b in
                                   zip([mine[0], mine[1], mine[2], mine[6], mine[8]], kin)))
    if ind is not None:
        vc_arg = vc if k % 2 else None
        for model, ref, slot in (("rigid-body", ref_r, "r"), ("paper", ref_p, "p")):
            pp = dict(p, model=model)
            got = ind.plant_rhs(pp, X, Fk, w1ck, tau, vc_arg)
            err = max(abs(a - b) / max(1.0, abs(b))
                      for a, b in zip([got[3], got[4], got[5], got[7]], ref))
            err = max(err, max(abs(a - b) for a, b in zip(got, mine)) if model == "rigid-body"
                      else max(abs(a - b) for a, b in
                               zip([got[0], got[1], got[2], got[6], got[8]], kin)))
            if slot == "r":
                worst_ir = max(worst_ir, err)
            else:
                worst_ip = max(worst_ip, err)
check("transcription rigid_body_rhs == sympy solution of M acc = rhs (%d random states, with "
      "and without current, bg, hull_mass)" % n_states, worst_t <= 1e-12,
      "max rel. error %.2e (tol 1e-12)" % worst_t)
check("transcription kinematics eq. (1), theta_dot = r, s_dot, servo lag eq. (21)",
      worst_kin <= 1e-12, "max error %.2e" % worst_kin)
if ind is not None:
    check("independent.py plant_rhs, model = \"rigid-body\" == sympy and transcription",
          worst_ir <= 1e-12, "max rel. error %.2e (tol 1e-12)" % worst_ir)
    check("independent.py plant_rhs, model = \"paper\" == sympy eqs. (2), (4), (19) (+ restoring "
          "moment, current)", worst_ip <= 1e-12, "max rel. error %.2e (tol 1e-12)" % worst_ip)

print("derive_rigid_body: %d check(s) failed (%.1f s)" % (len(FAILED), time.perf_counter() - T0)
      if FAILED else "derive_rigid_body: all checks passed (%.1f s)" % (time.perf_counter() - T0))
for name in FAILED:
    print("  FAILED: " + name)
sys.exit(1 if FAILED else 0)
