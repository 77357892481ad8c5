#!/usr/bin/env python3
"""Independent reference implementation (pure Python 3.11, standard library only) of

    "Tracking Control of Autonomous Underwater Vehicles with Internal Moving Mass"

as mmauv reads it (README, "The model as implemented"), and of the first-principles plant
derived in docs/model.md §11 (validation/derive_rigid_body.py checks that derivation).

Usage
    python3 validation/independent.py SCENARIO.toml OUT.csv
    python3 validation/independent.py --selfcheck

Notation is the paper's: inertial frame Oxy with gravity along -y (y is height, diving means
y decreasing), pitch angle theta (counter-clockwise positive), body velocities u (surge),
v (heave), r (pitch rate), point-mass offset s along the body x axis.
SNAME mapping: x -> x, y -> -z, theta -> theta, u -> u, v -> w, r -> q.

Plant state X = [x, y, theta, u, v, r, s, s_dot, w1]   (eq. (1), (2), (4), (19), (21)).

Plant models ([vehicle] model):
  "paper"       (default) eq. (2) with the interaction forces of eq. (4), the slot law of
                eq. (19) s_ddot = s r^2 - w1/m, the servo lag eq. (21).
  "rigid-body"  the Lagrangian model of docs/model.md §11: heave and pitch as eq. (2)+(4),
                surge with the force the mass exerts, and the slot law
                s_ddot = s r^2 - w1/m - (u_dot - v r) - g sin(theta); the coupled (u, s)
                accelerations are solved exactly.
Both take an optional hydrostatic restoring moment -hull_mass g bg sin(theta) in pitch
([vehicle] bg, hull_mass; default 0). The mass matrix stays the paper's diagonal one: the
hull's centre-of-gravity offset enters through this restoring moment only.

Servo ([controller] servo): "paper" (default, Section 3 exactly), "full" (feedforward of the
hull's acceleration along the slot and of the mass's weight along it, docs/model.md §11), and
"gravity" (the full servo without the hull-acceleration term; a validation-only variant for
the ablation in docs/model.md §11.8, not a mmauv key). [moving_mass] w1_max clamps the servo
command before eq. (21) (absent or inf: no limit, as in the paper).  [controller]
surge_interaction = "servo" (eq. (9)'s h with w = [w1, w2], the paper; the default with
servo = "paper") or "hull" (w1 + m g sin(theta), the force the first-principles hull feels;
the default with servo = "full", as in mmauv; the key itself is validation only, for the
ablations of docs/model.md §11.8).

Water current ([current] x, y: inertial, terms "constant" and "sine" only): the damping acts on
the velocity relative to the water, nu_r = nu - R^T(theta) V_c, in both plants; the Coriolis
and added-mass terms keep the ground velocity (README, "Deviations", item 7).

Simulation (Section 4, README "The model as implemented"): classic RK4, step h.  The controller
is evaluated once per control sample (every n = round(control_period/step) RK4 steps) from the
state at the start of the period; F (saturated) and w1c are held (zero-order hold) over the n
steps.  tau_d(t) and V_c(t) are evaluated at every RK4 stage time.  Step i starts at
t_i = float(i)*h (never accumulated); stage times t_i, t_i + 0.5*h, t_i + 0.5*h, t_i + h.

The lag T of eq. (21) is not given by the paper; scenario files give it ([moving_mass] lag),
mmauv's default is 0.1 s.  End stops of the slot are NOT modelled (the paper's unconstrained
slot).
"""

import bisect
import math
import sys
import time
import tomllib

# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------

# keys of the parameter set (plant and controller copy); model_error applies to these
PARAM_KEYS = ("m11", "m22", "m33", "x_u", "x_uu", "y_v", "y_vv", "n_r", "n_rr", "g",
              "mass", "lag", "slot_length")

CSV_HEADER = ("t,x,y,theta,u,v,r,s,s_dot,w1,x_d,y_d,ex,ey,e1,e2,F,s_c,w1c,V3")

# RK4 stability limit on the negative real axis (|h*lambda| < ~2.785) for the lag eq. (21)
RK4_REAL_STABILITY = 2.785


def params_from_scenario(sc):
    """Plant parameters p (exact) from [vehicle] and [moving_mass]."""
    veh = sc["vehicle"]
    mm = sc["moving_mass"]
    p = {k: float(veh[k]) for k in ("m11", "m22", "m33", "x_u", "x_uu", "y_v", "y_vv",
                                    "n_r", "n_rr", "g")}
    p["mass"] = float(mm["mass"])
    p["lag"] = float(mm["lag"])
    p["slot_length"] = float(mm["slot_length"])
    # first-principles plant and hydrostatics (docs/model.md §11)
    p["model"] = str(veh.get("model", "paper"))
    if p["model"] not in ("paper", "rigid-body"):
        raise SystemExit("vehicle.model must be \"paper\" or \"rigid-body\", not %r" % p["model"])
    p["bg"] = float(veh.get("bg", 0.0))
    p["hull_mass"] = float(veh.get("hull_mass", 0.0))
    if p["model"] == "rigid-body" and not p["m11"] > p["mass"]:
        raise SystemExit("vehicle.model = \"rigid-body\" needs m11 > mass (the hull's own surge mass"
                         " m11 - m must be positive)")
    # servo command limit (absent or inf: none, as in the paper)
    p["w1_max"] = float(mm.get("w1_max", math.inf))
    if not p["w1_max"] > 0.0:
        raise SystemExit("moving_mass.w1_max must be > 0")
    return p


def controller_params(p, model_error):
    """Controller's copy p_c = p * (1 + model_error[key]) (Remark 3, Section 4's "5% model
    inaccuracies"); missing key = 0."""
    pc = {}
    for k in PARAM_KEYS:
        err = float(model_error.get(k, 0.0))
        pc[k] = p[k] * (1.0 + err)
    return pc


# --------------------------------------------------------------------------------------------
# Heave / pitch accelerations: eq. (2) with the interaction forces of eq. (4)
# --------------------------------------------------------------------------------------------
#
# eq. (2), rows 2-3, with w2 = -m(2 s_dot r + s r_dot) and
#                       w3 = s(-m g cos(th) - m v_dot - m u r + w2)            (eq. 4):
#   m22 v_dot = -m11 u r - Y_v v - Y_vv|v|v - 2 m s_dot r - m s r_dot + tau2
#   m33 r_dot = (m11-m22) u v - N_r r - N_rr|r|r
#               - m g s cos(th) - m s v_dot - m s u r - 2 m s s_dot r - m s^2 r_dot + tau3
# i.e.
#   [[m22,   m s        ],  [v_dot]   [rhs_v]
#    [m s,   m33 + m s^2]]  [r_dot] = [rhs_r]
#   rhs_v = -m11 u r - (Y_v + Y_vv|v|) v - 2 m s_dot r + tau2
#   rhs_r = (m11-m22) u v - (N_r + N_rr|r|) r - m s (g cos(th) + u r + 2 s_dot r) + tau3
# det = m22 m33 + m s^2 (m22 - m) > 0 for m22 > m.
#
# Hydrostatic restoring moment (docs/model.md §11): with the hull's centre of gravity a
# distance bg below the CB, rhs_r gets -hull_mass g bg sin(th) (added only when it is nonzero,
# so that the paper's model is reproduced bit for bit).  With a water current, the heave damping
# acts on the relative heave velocity v_rel (the Coriolis/added-mass terms keep v, u).

def heave_pitch_accel(p, th, u, v, r, s, s_dot, tau2, tau3, v_rel=None):
    m = p["mass"]
    vd = v if v_rel is None else v_rel
    a11 = p["m22"]
    a12 = m * s
    a22 = p["m33"] + m * s * s
    rhs_v = (-p["m11"] * u * r - (p["y_v"] + p["y_vv"] * abs(vd)) * vd
             - 2.0 * m * s_dot * r + tau2)
    rhs_r = ((p["m11"] - p["m22"]) * u * v - (p["n_r"] + p["n_rr"] * abs(r)) * r
             - m * s * (p["g"] * math.cos(th) + u * r + 2.0 * s_dot * r) + tau3)
    k_rest = p.get("hull_mass", 0.0) * p["g"] * p.get("bg", 0.0)
    if k_rest != 0.0:
        rhs_r -= k_rest * math.sin(th)
    det = a11 * a22 - a12 * a12
    v_dot = (a22 * rhs_v - a12 * rhs_r) / det
    r_dot = (a11 * rhs_r - a12 * rhs_v) / det
    return v_dot, r_dot


# --------------------------------------------------------------------------------------------
# First-principles surge and slot accelerations (docs/model.md §11)
# --------------------------------------------------------------------------------------------
#
# Lagrange's equations in (x, y, theta, s), in body velocities, rows surge and slot:
#   m11 u_dot + m s_ddot = m22 v r + m s r^2 - d_u + F + tau1
#   m   u_dot + m s_ddot = m v r + m s r^2 - w1 - m g sin(th)
# (d_u = (X_u + X_uu|u_r|) u_r the surge damping; the servo pushes the mass with -w1 along the
# slot).  Their difference is the hull alone,
#   (m11 - m) u_dot = (m22 - m) v r - d_u + F + tau1 + w1 + m g sin(th),
# and the slot row gives s_ddot = s r^2 - w1/m - (u_dot - v r) - g sin(th).

def surge_slot_accel(p, th, u, v, r, s, w1, F, tau1, u_rel=None):
    m = p["mass"]
    ud = u if u_rel is None else u_rel
    sn = math.sin(th)
    u_dot = (((p["m22"] - m) * v * r - (p["x_u"] + p["x_uu"] * abs(ud)) * ud + F + tau1 + w1
              + m * p["g"] * sn) / (p["m11"] - m))
    s_ddot = s * r * r - w1 / m - (u_dot - v * r) - p["g"] * sn
    return u_dot, s_ddot


# --------------------------------------------------------------------------------------------
# Plant right-hand side
# --------------------------------------------------------------------------------------------

def plant_rhs(p, X, F, w1c, tau, vc=None):
    """dX/dt for held inputs F (already saturated), w1c (already clamped to w1_max), disturbance
    tau = (tau1,tau2,tau3) and inertial water current vc = (c_x, c_y) or None (none).
    p["model"] selects the paper's plant (default) or the first-principles one."""
    x, y, th, u, v, r, s, s_dot, w1 = X
    c = math.cos(th)
    sn = math.sin(th)
    # eq. (1): q_dot = R(theta) nu, theta_dot = r
    x_dot = c * u - sn * v
    y_dot = sn * u + c * v
    if vc is None:
        u_rel = v_rel = None
    else:
        # velocity relative to the water, nu_r = nu - R^T V_c (damping only)
        u_rel = u - (c * vc[0] + sn * vc[1])
        v_rel = v - (c * vc[1] - sn * vc[0])
    # eq. (2) rows 2-3 with eq. (4): 2x2 solve (the same in both plants)
    v_dot, r_dot = heave_pitch_accel(p, th, u, v, r, s, s_dot, tau[1], tau[2], v_rel)
    if p.get("model", "paper") == "rigid-body":
        u_dot, s_ddot = surge_slot_accel(p, th, u, v, r, s, w1, F, tau[0], u_rel)
    else:
        # eq. (2) row 1 (quadratic damping X_uu |u| u):
        #   m11 u_dot = m22 v r - X_u u - X_uu|u|u + F + w1 + tau1
        if u_rel is None:
            u_dot = (p["m22"] * v * r - p["x_u"] * u - p["x_uu"] * abs(u) * u + F + w1
                     + tau[0]) / p["m11"]
        else:
            u_dot = (p["m22"] * v * r - p["x_u"] * u_rel - p["x_uu"] * abs(u_rel) * u_rel + F
                     + w1 + tau[0]) / p["m11"]
        # eq. (19): s_ddot = s r^2 - w1/m
        s_ddot = s * r * r - w1 / p["mass"]
    # eq. (21): T w1_dot + w1 = w1c
    w1_dot = (w1c - w1) / p["lag"]
    return [x_dot, y_dot, r, u_dot, v_dot, r_dot, s_dot, s_ddot, w1_dot]


def rk4_step(f, t, X, h):
    """Classic RK4; f(t, X) -> list. Stage times t, t+h/2, t+h/2, t+h."""
    hh = 0.5 * h
    k1 = f(t, X)
    k2 = f(t + hh, [X[j] + hh * k1[j] for j in range(len(X))])
    k3 = f(t + hh, [X[j] + hh * k2[j] for j in range(len(X))])
    k4 = f(t + h, [X[j] + h * k3[j] for j in range(len(X))])
    return [X[j] + (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]) for j in range(len(X))]


# --------------------------------------------------------------------------------------------
# Disturbance tau_d(t)
# --------------------------------------------------------------------------------------------

def make_disturbance(dist_tbl):
    channels = []
    for name in ("surge", "heave", "pitch"):
        terms = []
        for term in dist_tbl.get(name, []):
            kind = term["kind"]
            if kind == "constant":
                terms.append(("constant", float(term["value"]), 0.0, 0.0))
            elif kind == "sine":
                terms.append(("sine", float(term["amplitude"]), float(term["omega"]),
                              float(term.get("phase", 0.0))))
            else:
                raise ValueError("unknown disturbance term kind %r" % kind)
        channels.append(terms)

    def tau_d(t):
        out = []
        for terms in channels:
            acc = 0.0
            for kind, a, w, ph in terms:
                if kind == "constant":
                    acc += a
                else:
                    acc += a * math.sin(w * t + ph)
            out.append(acc)
        return out

    return tau_d


def make_current(cur_tbl):
    """Inertial water current V_c(t) = (c_x, c_y) from [current] x, y (arrays of "constant" and
    "sine" terms, summed, as for the disturbance); None when there is no term at all."""
    chans = []
    for name in ("x", "y"):
        terms = []
        for term in cur_tbl.get(name, []):
            kind = term["kind"]
            if kind == "constant":
                terms.append(("constant", float(term["value"]), 0.0, 0.0))
            elif kind == "sine":
                terms.append(("sine", float(term["amplitude"]), float(term["omega"]),
                              float(term.get("phase", 0.0))))
            else:
                raise SystemExit("current term kind %r is not modelled here (constant, sine only)"
                                 % kind)
        chans.append(terms)
    if not chans[0] and not chans[1]:
        return None

    def current(t):
        out = []
        for terms in chans:
            acc = 0.0
            for kind, a, w, ph in terms:
                acc += a if kind == "constant" else a * math.sin(w * t + ph)
            out.append(acc)
        return out

    return current


# --------------------------------------------------------------------------------------------
# Desired trajectories: ref(t) -> ((x_d, y_d), (xd_dot, yd_dot), (xd_ddot, yd_ddot))
# --------------------------------------------------------------------------------------------

def make_paper_dive(tr):
    """Section 4, read as a continuous curve (the printed 2 cos(0.01 t) - 2.2 jumps at both
    joints; README, "Deviations", item 1): x_d = x0 + speed t;
    y_d = y0 (t <= t1), y0 - a(1 - cos(w(t - t1))) (t1 < t <= t1 + pi/w), y0 - 2a (after)."""
    x0 = float(tr["x0"]); speed = float(tr["speed"])
    y0 = float(tr["y0"]); a = float(tr["amplitude"]); w = float(tr["omega"])
    t1 = float(tr["t_start"])
    t2 = t1 + math.pi / w

    def ref(t):
        xd = x0 + speed * t
        if t <= t1:
            yd, ydd, yddd = y0, 0.0, 0.0
        elif t <= t2:
            ph = w * (t - t1)
            yd = y0 - a * (1.0 - math.cos(ph))
            ydd = -a * w * math.sin(ph)
            yddd = -a * w * w * math.cos(ph)
        else:
            yd, ydd, yddd = y0 - 2.0 * a, 0.0, 0.0
        return (xd, yd), (speed, ydd), (0.0, yddd)

    return ref


def make_line(tr):
    x0 = float(tr["x0"]); y0 = float(tr["y0"]); vx = float(tr["vx"]); vy = float(tr["vy"])

    def ref(t):
        return (x0 + vx * t, y0 + vy * t), (vx, vy), (0.0, 0.0)

    return ref


def make_sine(tr):
    x0 = float(tr["x0"]); y0 = float(tr["y0"]); vx = float(tr["vx"]); vy = float(tr["vy"])
    a = float(tr["amplitude"]); w = float(tr["omega"]); ph = float(tr.get("phase", 0.0))

    def ref(t):
        arg = w * t + ph
        sa = math.sin(arg)
        ca = math.cos(arg)
        return ((x0 + vx * t, y0 + vy * t + a * sa),
                (vx, vy + a * w * ca),
                (0.0, -a * w * w * sa))

    return ref


class NaturalCubicSpline:
    """Natural cubic spline (S'' = 0 at both ends) through (ts[i], ys[i]); linear
    extrapolation with the end slope outside [ts[0], ts[-1]] (acceleration 0 there)."""

    def __init__(self, ts, ys):
        n = len(ts) - 1
        if n < 1:
            raise ValueError("spline needs at least 2 points")
        hs = [ts[i + 1] - ts[i] for i in range(n)]
        if any(hi <= 0.0 for hi in hs):
            raise ValueError("waypoint times must be strictly increasing")
        M = [0.0] * (n + 1)  # second derivatives at knots, M[0] = M[n] = 0
        if n >= 2:
            # h[i-1] M[i-1] + 2(h[i-1]+h[i]) M[i] + h[i] M[i+1]
            #     = 6((y[i+1]-y[i])/h[i] - (y[i]-y[i-1])/h[i-1]),  i = 1..n-1  (Thomas algorithm)
            m = n - 1
            sub = [hs[i - 1] for i in range(1, n)]
            dia = [2.0 * (hs[i - 1] + hs[i]) for i in range(1, n)]
            sup = [hs[i] for i in range(1, n)]
            rhs = [6.0 * ((ys[i + 1] - ys[i]) / hs[i] - (ys[i] - ys[i - 1]) / hs[i - 1])
                   for i in range(1, n)]
            for k in range(1, m):
                fac = sub[k] / dia[k - 1]
                dia[k] -= fac * sup[k - 1]
                rhs[k] -= fac * rhs[k - 1]
            sol = [0.0] * m
            sol[m - 1] = rhs[m - 1] / dia[m - 1]
            for k in range(m - 2, -1, -1):
                sol[k] = (rhs[k] - sup[k] * sol[k + 1]) / dia[k]
            for k in range(m):
                M[k + 1] = sol[k]
        self.ts = list(ts)
        self.ys = list(ys)
        self.hs = hs
        self.M = M
        self.n = n
        self.slope0 = self._eval_in(0, ts[0])[1]
        self.slope1 = self._eval_in(n - 1, ts[n])[1]

    def _eval_in(self, i, t):
        h = self.hs[i]
        a = self.ts[i + 1] - t
        b = t - self.ts[i]
        Mi = self.M[i]; Mj = self.M[i + 1]
        ci = self.ys[i] / h - Mi * h / 6.0
        cj = self.ys[i + 1] / h - Mj * h / 6.0
        pos = Mi * a ** 3 / (6.0 * h) + Mj * b ** 3 / (6.0 * h) + ci * a + cj * b
        vel = -Mi * a * a / (2.0 * h) + Mj * b * b / (2.0 * h) - ci + cj
        acc = Mi * a / h + Mj * b / h
        return pos, vel, acc

    def __call__(self, t):
        ts = self.ts
        if t < ts[0]:
            return self.ys[0] + self.slope0 * (t - ts[0]), self.slope0, 0.0
        if t > ts[-1]:
            return self.ys[-1] + self.slope1 * (t - ts[-1]), self.slope1, 0.0
        i = bisect.bisect_right(ts, t) - 1       # t_i <= t < t_{i+1}; last interval holds t_n
        i = min(max(i, 0), self.n - 1)
        return self._eval_in(i, t)


def make_waypoints(tr):
    pts = tr["points"]
    if len(pts) < 2:
        raise ValueError("waypoints need at least 2 points")
    ts = [float(p[0]) for p in pts]
    sx = NaturalCubicSpline(ts, [float(p[1]) for p in pts])
    sy = NaturalCubicSpline(ts, [float(p[2]) for p in pts])

    def ref(t):
        px, vx, ax = sx(t)
        py, vy, ay = sy(t)
        return (px, py), (vx, vy), (ax, ay)

    return ref


def make_reference(tr):
    kind = tr["kind"]
    if kind == "paper-dive":
        return make_paper_dive(tr)
    if kind == "line":
        return make_line(tr)
    if kind == "sine":
        return make_sine(tr)
    if kind == "waypoints":
        return make_waypoints(tr)
    raise ValueError("unknown trajectory kind %r" % kind)


# --------------------------------------------------------------------------------------------
# Backstepping controller (Section 2, Step 1-2; Section 3)
# --------------------------------------------------------------------------------------------

def error_and_gamma(th, q, qd, qd_dot):
    """e_q = R^T (q - q_d) (Section 2), gamma = R^T q_d_dot (eq. 16)."""
    c = math.cos(th); sn = math.sin(th)
    dx = q[0] - qd[0]; dy = q[1] - qd[1]
    e1 = c * dx + sn * dy
    e2 = -sn * dx + c * dy
    g1 = c * qd_dot[0] + sn * qd_dot[1]
    g2 = -sn * qd_dot[0] + c * qd_dot[1]
    return e1, e2, g1, g2


def sigma_law(pc, gains, e1, e2, u, v, g1, g2, w1, w2):
    """sigma = B^-1 (-h - M^-1 e_q - k_z M^-1 z2)   (the form that gives the -k_z z2^T z2 term of
    eq. (12); the printed form before eq. (11) is garbled).  Returns (sigma1, sigma2, z21, z22, b22)."""
    m11 = pc["m11"]; m22 = pc["m22"]
    k_e = gains["k_e"]; k_z = gains["k_z"]
    d1, d2 = gains["delta"]
    # z1 = nu - nu^d = nu + k_e M^-1 e_q ; z2 = z1 - delta
    z21 = u + k_e * e1 / m11 - d1
    z22 = v + k_e * e2 / m22 - d2
    # h = -D(nu) nu + w + k_e (nu - R^T q_d_dot)    (eq. 9), quadratic D, w = [w1, w2] (no tau_d)
    hv1 = -(pc["x_u"] + pc["x_uu"] * abs(u)) * u + w1 + k_e * (u - g1)
    hv2 = -(pc["y_v"] + pc["y_vv"] * abs(v)) * v + w2 + k_e * (v - g2)
    c1 = -hv1 - e1 / m11 - k_z * z21 / m11
    c2 = -hv2 - e2 / m22 - k_z * z22 / m22
    # B = [[1, m22 d2], [0, -m11 d1]] (upper triangular) -> back substitution
    b12 = m22 * d2
    b22 = -m11 * d1
    sigma2 = c2 / b22
    sigma1 = c1 - b12 * sigma2
    return sigma1, sigma2, z21, z22, b22


def alpha_dot_law(pc, gains, th, e1, e2, u, v, r, g1, g2, qd_ddot, w2, b22):
    """alpha_dot = d/dt sigma[1] along the model eq. (5), w held constant.

    sigma[1] = c2 / b22 with
        c2 = (Y_v + Y_vv|v|) v - w2 - k_e (v - g2) - e2/m22 - k_z (v + k_e e2/m22 - d2)/m22
    which depends on (v, e2, g2) only, so
        c2_dot = (Y_v + 2 Y_vv |v|) v_dot - k_e (v_dot - g2_dot) - e2_dot/m22
                 - k_z (v_dot + k_e e2_dot/m22)/m22          [d/dt(|v|v) = 2|v| v_dot]
    with
        e2_dot = -e1 r + v - g2                   (eq. 6: e_q' = -S(1) e_q r + nu - R^T q_d')
        g2_dot = -g1 r + (R^T q_d'')_2            (gamma' = -S(1) gamma r + R^T q_d'')
        v_dot  = (-m11 u r - (Y_v + Y_vv|v|) v + w2)/m22     (eq. 5, row 2, w constant)
    """
    m11 = pc["m11"]; m22 = pc["m22"]
    k_e = gains["k_e"]; k_z = gains["k_z"]
    c = math.cos(th); sn = math.sin(th)
    e2_dot = -e1 * r + v - g2
    g2_dot = -g1 * r + (-sn * qd_ddot[0] + c * qd_ddot[1])
    v_dot = (-m11 * u * r - (pc["y_v"] + pc["y_vv"] * abs(v)) * v + w2) / m22
    c2_dot = ((pc["y_v"] + 2.0 * pc["y_vv"] * abs(v)) * v_dot - k_e * (v_dot - g2_dot)
              - e2_dot / m22 - k_z * (v_dot + k_e * e2_dot / m22) / m22)
    return c2_dot / b22


def backstepping(pc, gains, limits, X, ref_t):
    """One controller sample. X = measured state; ref_t = (q_d, q_d_dot, q_d_ddot) at the sample.
    Returns dict with F (saturated), F_raw, s_c, w1c, e1, e2, V3, guard flag, ..."""
    x, y, th, u, v, r, s, s_dot, w1 = X
    qd, qd_dot, qd_ddot = ref_t
    m = pc["mass"]; T = pc["lag"]
    m11 = pc["m11"]; m22 = pc["m22"]; m33 = pc["m33"]
    d1, d2 = gains["delta"]

    e1, e2, g1, g2 = error_and_gamma(th, (x, y), qd, qd_dot)

    # controller's v_dot, r_dot: same 2x2 solve on its own model, tau = 0 (Remark 3)
    v_dot, r_dot = heave_pitch_accel(pc, th, u, v, r, s, s_dot, 0.0, 0.0)
    # eq. (4) (w2 with s r_dot: the printed s r r_dot has the wrong units), and A of Section 1:
    # w3 = -sA + w3', w3' = s w2
    w2 = -m * (2.0 * s_dot * r + s * r_dot)
    A = m * (pc["g"] * math.cos(th) + v_dot + u * r)
    guarded = False
    if abs(A) < gains["a_min"]:                 # Section 1's regulation of A: keep sign, clamp |A|
        A = gains["a_min"] if A >= 0.0 else -gains["a_min"]
        guarded = True

    # Step 1: sigma, F = [1,0] sigma (eq. 11), saturated (Remark 1)
    # The surge interaction of eq. (9)'s h is w1 (the paper).  With surge_interaction = "hull"
    # (mmauv's servo = "full") it is the force the first-principles hull feels, w1 + m g sin(th),
    # the servo force plus the mass's weight along the slot (the term m (u_dot - v r) is left
    # out: a few mN in the paper's experiments).
    if gains.get("surge_interaction", "servo") == "hull":
        w1_h = w1 + m * pc["g"] * math.sin(th)
    else:
        w1_h = w1
    sigma1, alpha, z21, z22, b22 = sigma_law(pc, gains, e1, e2, u, v, g1, g2, w1_h, w2)
    F_raw = sigma1
    F = min(max(F_raw, limits["f_min"]), limits["f_max"])

    # Step 2: z3 = r - [0,1] sigma, s from eq. (14) saturated to [-l/2, l/2] (Remark 1)
    z3 = r - alpha
    alpha_dot = alpha_dot_law(pc, gains, th, e1, e2, u, v, r, g1, g2, qd_ddot, w2, b22)
    # h1 = (m11 - m22) u v - N_r r - N_rr|r|r + w3''   (eq. 13), w3'' = s w2 (no tau_d)
    h1 = (m11 - m22) * u * v - pc["n_r"] * r - pc["n_rr"] * abs(r) * r + s * w2
    # z2^T M S(1) M delta,  M S(1) M = [[0, -m11 m22], [m11 m22, 0]]
    zmsmd = m11 * m22 * (-z21 * d2 + z22 * d1)
    s_raw = (h1 - m33 * alpha_dot - zmsmd + gains["k_s"] * z3) / A      # eq. (14)
    half_l = 0.5 * pc["slot_length"]
    s_c = min(max(s_raw, -half_l), half_l)

    # Section 3: point-mass servo
    servo = gains.get("servo", "paper")
    if servo == "paper":
        s_ddot = s * r * r - w1 / m                                            # eq. (19)
        w1d = m * (gains["k_d"] * s_dot + s * r * r + gains["k_p"] * (s - s_c))  # eq. (20)
        w1d_dot = m * (gains["k_d"] * s_ddot + s_dot * r * r + 2.0 * s * r * r_dot
                       + gains["k_p"] * s_dot)                             # s_c_dot = 0 (Section 3)
        a_hull = None
    else:
        # Full servo (docs/model.md §11): the first-principles slot law of the controller's model
        # s_ddot = s r^2 - w1/m - (u_dot - v r) - g sin(th), with u_dot of its (u, s) rows at the
        # measured state, the measured w1 and this sample's unsaturated thrust demand; no
        # disturbance, no current, no restoring moment.
        u_dot_m, s_ddot = surge_slot_accel(pc, th, u, v, r, s, w1, F_raw, 0.0)
        a_hull = u_dot_m - v * r
        g_ = pc["g"]
        ff = a_hull if servo == "full" else 0.0          # "gravity": without the a_hull term
        w1d = m * (gains["k_d"] * s_dot + s * r * r + gains["k_p"] * (s - s_c) - ff
                   - g_ * math.sin(th))
        # a_hull held over the sample (its derivative neglected), s_c_dot = 0
        w1d_dot = m * (gains["k_d"] * s_ddot + s_dot * r * r + 2.0 * s * r * r_dot
                       + gains["k_p"] * s_dot - g_ * math.cos(th) * r)
    w1c = w1 + T * w1d_dot - gains["k_w"] * T * (w1 - w1d)                 # after eq. (22)

    # V3 (Step 2)
    V3 = (0.5 * (e1 * e1 + e2 * e2)
          + 0.5 * (m11 * m11 * z21 * z21 + m22 * m22 * z22 * z22)
          + 0.5 * m33 * z3 * z3)

    return {"F": F, "F_raw": F_raw, "alpha": alpha, "alpha_dot": alpha_dot, "z3": z3,
            "s_raw": s_raw, "s_c": s_c, "w1c": w1c, "w1d": w1d, "e1": e1, "e2": e2,
            "V3": V3, "guarded": guarded, "A": A, "w2": w2, "r_dot": r_dot,
            "w1d_dot": w1d_dot, "s_ddot_m": s_ddot, "a_hull": a_hull}


# --------------------------------------------------------------------------------------------
# Open-loop controller
# --------------------------------------------------------------------------------------------

def make_open_loop(ctl):
    if "inputs" in ctl:
        rows = [(float(a), float(b), float(c)) for a, b, c in ctl["inputs"]]
        if not rows:
            raise ValueError("open-loop inputs table is empty")

        def inputs(t):
            if t <= rows[0][0]:
                return rows[0][1], rows[0][2]
            if t >= rows[-1][0]:
                return rows[-1][1], rows[-1][2]
            ts = [r_[0] for r_ in rows]
            j = bisect.bisect_right(ts, t) - 1
            t0, F0, w0 = rows[j]
            t1, F1, w1 = rows[j + 1]
            lam = (t - t0) / (t1 - t0)
            return F0 + (F1 - F0) * lam, w0 + (w1 - w0) * lam
    else:
        Fc = float(ctl["F"]); wc = float(ctl["w1c"])

        def inputs(t):
            return Fc, wc
    return inputs


# --------------------------------------------------------------------------------------------
# Simulation
# --------------------------------------------------------------------------------------------

def fmt(v):
    return "" if v is None else repr(float(v))


def diverged(p, X):
    """mmauv's divergence test (README, "Deviations", item 6): a non-finite state or one beyond
    |x|, |y| > 1e6 m, |u|, |v| > 100 m/s, |r| > 100 rad/s, |s| > 1000 l, |s_dot| > 1000 m/s,
    |w1| > 1e7 N.  Returns a description or None."""
    names = ("x", "y", "theta", "u", "v", "r", "s", "s_dot", "w1")
    bounds = (1e6, 1e6, math.inf, 100.0, 100.0, 100.0, 1000.0 * p["slot_length"], 1000.0, 1e7)
    for name, val, lim in zip(names, X, bounds):
        if not math.isfinite(val):
            return "%s is not finite" % name
        if abs(val) > lim:
            return "|%s| = %g > %g" % (name, abs(val), lim)
    return None


def clamp_servo(w1c, w1_max):
    """Servo command limit: w1c_applied = clamp(w1c, -w1_max, w1_max) (inf: unchanged)."""
    if w1_max == math.inf:
        return w1c
    return min(max(w1c, -w1_max), w1_max)


def simulate(sc, out_path, stats=None):
    """Runs scenario sc and writes the CSV to out_path.  Returns the number of samples where the
    |A| guard acted.  If stats is a dict it receives "diverged" (None or (t, reason))."""
    sim = sc["simulation"]
    duration = float(sim["duration"])
    h = float(sim["step"])
    cp = float(sim["control_period"])
    n = round(cp / h)
    if n < 1 or abs(n * h - cp) > 1e-9 * max(1.0, cp):
        raise SystemExit("control_period must be an integer multiple of step")
    N = round(duration / cp)

    p = params_from_scenario(sc)
    mm = sc["moving_mass"]
    if bool(mm.get("end_stops", False)):
        print("warning: end_stops = true, but slot end stops are NOT modelled here "
              "(unconstrained slot)", file=sys.stderr)
    if h / p["lag"] >= RK4_REAL_STABILITY:       # RK4 on eq. (21)
        raise SystemExit("step/lag = %g >= %g: RK4 unstable on the lag equation (21)"
                         % (h / p["lag"], RK4_REAL_STABILITY))

    ctl = sc["controller"]
    kind = ctl["kind"]
    limits = {"f_min": float(sc["thruster"]["f_min"]), "f_max": float(sc["thruster"]["f_max"])}
    ref = make_reference(sc["trajectory"])
    tau_d = make_disturbance(sc.get("disturbance", {}))
    current = make_current(sc.get("current", {}))

    if kind == "backstepping":
        pc = controller_params(p, ctl.get("model_error", {}))
        gains = {k: float(ctl[k]) for k in ("k_e", "k_z", "k_s", "k_d", "k_p", "k_w", "a_min")}
        gains["delta"] = (float(ctl["delta"][0]), float(ctl["delta"][1]))
        if gains["delta"][0] == 0.0:
            raise SystemExit("delta[0] must be nonzero (B singular)")
        gains["servo"] = str(ctl.get("servo", "paper"))
        if gains["servo"] not in ("paper", "full", "gravity"):
            raise SystemExit("controller.servo must be \"paper\" or \"full\" (or the validation-only"
                             " \"gravity\"), not %r" % gains["servo"])
        # mmauv's servo = "full" also reads the surge interaction of eq. (9)'s h as the force
        # the first-principles hull feels (docs/model.md §11); the key lets the ablations of
        # docs/model.md §11 switch it separately.
        default = "hull" if gains["servo"] == "full" else "servo"
        gains["surge_interaction"] = str(ctl.get("surge_interaction", default))
        if gains["surge_interaction"] not in ("servo", "hull"):
            raise SystemExit("controller.surge_interaction must be \"servo\" or \"hull\"")
        if gains["servo"] != "paper" and not pc["m11"] > pc["mass"]:
            raise SystemExit("controller.servo = %r needs the controller's m11 > mass"
                             % gains["servo"])
    elif kind == "open-loop":
        ol = make_open_loop(ctl)
    else:
        raise SystemExit("unknown controller kind %r" % kind)

    ini = sc["initial"]
    X = [float(ini[k]) for k in ("x", "y", "theta", "u", "v", "r", "s", "s_dot", "w1")]

    guard_count = 0
    lost = None
    lines = [CSV_HEADER]
    for k in range(N + 1):
        t = float(k * n) * h
        ref_t = ref(t)
        (xd, yd) = ref_t[0]
        why = diverged(p, X)
        if why is not None:
            lost = (t, why)
            break
        if kind == "backstepping":
            out = backstepping(pc, gains, limits, X, ref_t)
            if out["guarded"]:
                guard_count += 1
            F, w1c = out["F"], out["w1c"]
            e1, e2, s_c, V3 = out["e1"], out["e2"], out["s_c"], out["V3"]
        else:
            F_ol, w1c = ol(t)
            F = min(max(F_ol, limits["f_min"]), limits["f_max"])
            e1 = e2 = s_c = V3 = None
        w1c = clamp_servo(w1c, p["w1_max"])          # the applied command (written to the CSV)
        row = [t] + X + [xd, yd, X[0] - xd, X[1] - yd, e1, e2, F, s_c, w1c, V3]
        lines.append(",".join(fmt(c) for c in row))
        if k == N:
            break

        if current is None:
            def f(tt, XX, F=F, w1c=w1c):
                return plant_rhs(p, XX, F, w1c, tau_d(tt))
        else:
            def f(tt, XX, F=F, w1c=w1c):
                return plant_rhs(p, XX, F, w1c, tau_d(tt), current(tt))

        try:
            for i in range(k * n, (k + 1) * n):
                X = rk4_step(f, float(i) * h, X, h)
        except (OverflowError, ValueError, ZeroDivisionError) as exc:
            lost = (t, "arithmetic failure in the step after t = %g: %s" % (t, exc))
            break

    with open(out_path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    if stats is not None:
        stats["diverged"] = lost
    if lost is not None:
        print("diverged at t = %g: %s (CSV written up to the last sample before)" % lost,
              file=sys.stderr)
    return guard_count


# --------------------------------------------------------------------------------------------
# Self-check
# --------------------------------------------------------------------------------------------

def selfcheck():
    import random
    rnd = random.Random(12345)
    ok = True

    def report(name, err, tol):
        nonlocal ok
        flag = "ok" if err <= tol else "FAIL"
        if err > tol:
            ok = False
        print("  %-62s %.3e (tol %.1e) %s" % (name, err, tol, flag))

    p = {"m11": 215.0, "m22": 265.0, "m33": 80.0, "x_u": 70.0, "x_uu": 100.0, "y_v": 100.0,
         "y_vv": 200.0, "n_r": 50.0, "n_rr": 100.0, "g": 9.81, "mass": 1.0, "lag": 0.1,
         "slot_length": 0.2}
    refs = {
        "paper-dive": make_paper_dive({"x0": 0.1, "speed": 0.01, "y0": -0.2, "amplitude": 2.0,
                                       "omega": 0.01, "t_start": 300.0}),
        "sine": make_sine({"x0": 0.3, "y0": -1.0, "vx": 0.02, "vy": -0.003, "amplitude": 0.7,
                           "omega": 0.05, "phase": 0.4}),
        "waypoints": make_waypoints({"points": [[0.0, 0.0, 0.0], [50.0, 1.0, -0.5],
                                                [120.0, 1.5, -2.0], [200.0, 3.0, -2.2],
                                                [260.0, 3.2, -1.0]]}),
    }
    times = {"paper-dive": [150.0, 350.0, 500.0, 700.0], "sine": [10.0, 77.0],
             "waypoints": [-5.0, 25.0, 90.0, 170.0, 255.0, 300.0]}

    # 1. trajectory derivatives by central differences
    print("1. trajectory derivatives vs central finite differences")
    for name, ref in refs.items():
        worst = 0.0
        for t in times[name]:
            eps = 1e-3
            (q, qdot, qddot) = ref(t)
            qp, qpd, _ = ref(t + eps)
            qm, qmd, _ = ref(t - eps)
            for j in range(2):
                worst = max(worst, abs((qp[j] - qm[j]) / (2 * eps) - qdot[j]),
                            abs((qpd[j] - qmd[j]) / (2 * eps) - qddot[j]))
        report("%s q_d_dot, q_d_ddot" % name, worst, 1e-7)
    sp = NaturalCubicSpline([0.0, 1.0, 3.0, 4.0], [0.0, 2.0, -1.0, 0.5])
    e = max(abs(sp(t)[0] - yv) for t, yv in [(0.0, 0.0), (1.0, 2.0), (3.0, -1.0), (4.0, 0.5)])
    e = max(e, abs(sp(0.0)[2]), abs(sp(4.0)[2]))
    e = max(e, abs(sp(1.0 - 1e-12)[2] - sp(1.0)[2]), abs(sp(3.0 - 1e-12)[1] - sp(3.0)[1]))
    report("spline interpolates, natural ends, C2 at knots", e, 1e-9)

    # 2. 2x2 heave/pitch solve satisfies eq. (2) rows 2-3 with w2, w3 of eq. (4)
    print("2. heave/pitch 2x2 solve vs eq. (2)+(4) residuals")
    worst = 0.0
    for _ in range(20):
        th, u, v, r = rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-.5, .5), rnd.uniform(-.5, .5)
        s, sd, t2, t3 = rnd.uniform(-.1, .1), rnd.uniform(-.2, .2), rnd.uniform(-1, 1), rnd.uniform(-1, 1)
        vd, rd = heave_pitch_accel(p, th, u, v, r, s, sd, t2, t3)
        m = p["mass"]
        w2 = -m * (2 * sd * r + s * rd)
        w3 = s * (-m * p["g"] * math.cos(th) - m * vd - m * u * r + w2)
        res2 = p["m22"] * vd - (-p["m11"] * u * r - p["y_v"] * v - p["y_vv"] * abs(v) * v + w2 + t2)
        res3 = p["m33"] * rd - ((p["m11"] - p["m22"]) * u * v - p["n_r"] * r
                                - p["n_rr"] * abs(r) * r + w3 + t3)
        worst = max(worst, abs(res2), abs(res3))
    report("max residual", worst, 1e-11)

    # common random controller states
    def random_case(name):
        pc = controller_params(p, {k: rnd.uniform(-0.05, 0.05) for k in PARAM_KEYS})
        gains = {"k_e": rnd.uniform(10, 100), "k_z": rnd.uniform(10, 100),
                 "k_s": rnd.uniform(10, 100), "k_d": 1.0, "k_p": 0.8, "k_w": 10.0,
                 "a_min": 0.981, "delta": (rnd.uniform(-0.05, -0.005), rnd.uniform(-0.01, 0.01))}
        t = rnd.choice(times[name])
        qd = refs[name](t)[0]
        X = [qd[0] + rnd.uniform(-.5, .5), qd[1] + rnd.uniform(-.5, .5), rnd.uniform(-.6, .6),
             rnd.uniform(-.3, .3), rnd.uniform(-.2, .2), rnd.uniform(-.2, .2),
             rnd.uniform(-.1, .1), rnd.uniform(-.1, .1), rnd.uniform(-.5, .5)]
        return pc, gains, t, X

    def frozen_flow(pc, F, w1, w2, rdot_fn):
        """Design model eq. (1), (5) with w = [w1, w2] frozen; state [x, y, th, u, v, r]."""
        def f(t, Y):
            x, y, th, u, v, r = Y
            c = math.cos(th); sn = math.sin(th)
            ud = (pc["m22"] * v * r - (pc["x_u"] + pc["x_uu"] * abs(u)) * u + F + w1) / pc["m11"]
            vd = (-pc["m11"] * u * r - (pc["y_v"] + pc["y_vv"] * abs(v)) * v + w2) / pc["m22"]
            return [c * u - sn * v, sn * u + c * v, r, ud, vd, rdot_fn(Y)]
        return f

    def alpha_of(pc, gains, ref, t, Y, w1, w2):
        x, y, th, u, v, r = Y
        qd, qdd, _ = ref(t)
        e1, e2, g1, g2 = error_and_gamma(th, (x, y), qd, qdd)
        return sigma_law(pc, gains, e1, e2, u, v, g1, g2, w1, w2)

    # 3. alpha_dot vs central finite difference of alpha along the flow (w frozen)
    print("3. alpha_dot (analytic) vs central FD of alpha along the flow, w frozen")
    for name in refs:
        worst = 0.0
        for _ in range(8):
            pc, gains, t, X = random_case(name)
            ref = refs[name]
            out = backstepping(pc, gains, {"f_min": -1e9, "f_max": 1e9}, X, ref(t))
            w1, w2 = X[8], out["w2"]
            rd0 = rnd.uniform(-0.05, 0.05)   # r_dot is irrelevant (alpha does not depend on r)
            f = frozen_flow(pc, out["F"], w1, w2, lambda Y: rd0)
            Y0 = X[:6]
            eps = 1e-4
            Yp = rk4_step(f, t, Y0, eps)
            Ym = rk4_step(f, t, Y0, -eps)
            ap = alpha_of(pc, gains, ref, t + eps, Yp, w1, w2)[1]
            am = alpha_of(pc, gains, ref, t - eps, Ym, w1, w2)[1]
            fd = (ap - am) / (2 * eps)
            worst = max(worst, abs(fd - out["alpha_dot"]) / max(1.0, abs(out["alpha_dot"])))
        report("%s: max rel. error" % name, worst, 1e-6)

    # 4. Lyapunov identity: along the design model with the unsaturated F and s of eq. (11), (14),
    #    dV3/dt must equal eq. (15): -k_e e^T M^-1 e - k_z |z2|^2 - k_s z3^2 + e^T delta - e^T gamma
    print("4. dV3/dt (central FD along design model eq. 5) vs eq. (15)")
    for name in refs:
        worst = 0.0
        for _ in range(8):
            pc, gains, t, X = random_case(name)
            ref = refs[name]
            out = backstepping(pc, gains, {"f_min": -1e9, "f_max": 1e9}, X, ref(t))
            if out["guarded"]:
                continue
            w1, w2, A, s_use = X[8], out["w2"], out["A"], out["s_raw"]

            w3p = X[6] * w2    # w3' = s w2 at the measured s, frozen like w (h1 of eq. 13)

            def rdot_fn(Y, pc=pc, A=A, s_use=s_use, w3p=w3p):
                x, y, th, u, v, r = Y
                return ((pc["m11"] - pc["m22"]) * u * v - pc["n_r"] * r - pc["n_rr"] * abs(r) * r
                        - s_use * A + w3p) / pc["m33"]                  # eq. (5) row 3
            f = frozen_flow(pc, out["F_raw"], w1, w2, rdot_fn)

            def V3_of(tt, Y):
                s1, al, z21, z22, _ = alpha_of(pc, gains, ref, tt, Y, w1, w2)
                qd, qdd, _ = ref(tt)
                e1, e2, _, _ = error_and_gamma(Y[2], (Y[0], Y[1]), qd, qdd)
                z3 = Y[5] - al
                return (0.5 * (e1 * e1 + e2 * e2)
                        + 0.5 * (pc["m11"] ** 2 * z21 ** 2 + pc["m22"] ** 2 * z22 ** 2)
                        + 0.5 * pc["m33"] * z3 * z3)
            Y0 = X[:6]

            def cdiff(eps):
                return (V3_of(t + eps, rk4_step(f, t, Y0, eps))
                        - V3_of(t - eps, rk4_step(f, t, Y0, -eps))) / (2 * eps)
            fd = (4.0 * cdiff(5e-4) - cdiff(1e-3)) / 3.0      # Richardson: O(eps^4)
            qd, qdd, _ = ref(t)
            e1, e2, g1, g2 = error_and_gamma(X[2], (X[0], X[1]), qd, qdd)
            s1, al, z21, z22, _ = alpha_of(pc, gains, ref, t, Y0, w1, w2)
            z3 = X[5] - al
            d1, d2 = gains["delta"]
            terms = (-gains["k_e"] * (e1 * e1 / pc["m11"] + e2 * e2 / pc["m22"]),
                     -gains["k_z"] * (z21 * z21 + z22 * z22), -gains["k_s"] * z3 * z3,
                     e1 * d1 + e2 * d2, -(e1 * g1 + e2 * g2))
            pred = sum(terms)
            worst = max(worst, abs(fd - pred) / max(1.0, sum(abs(c_) for c_ in terms)))
        report("%s: max rel. error" % name, worst, 1e-6)

    # 5. point-mass servo: w1e_dot = -k_w w1e (eq. 23) with w1c of Section 3, at the held inputs
    print("5. eq. (23): (w1c - w1)/T - w1d_dot == -k_w (w1 - w1d)")
    worst = 0.0
    for _ in range(10):
        pc, gains, t, X = random_case("sine")
        out = backstepping(pc, gains, {"f_min": -1e9, "f_max": 1e9}, X, refs["sine"](t))
        x, y, th, u, v, r, s, sd, w1 = X
        vd, rd = heave_pitch_accel(pc, th, u, v, r, s, sd, 0.0, 0.0)
        sdd = s * r * r - w1 / pc["mass"]
        w1d_dot = pc["mass"] * (gains["k_d"] * sdd + sd * r * r + 2 * s * r * rd + gains["k_p"] * sd)
        lhs = (out["w1c"] - w1) / pc["lag"] - w1d_dot
        worst = max(worst, abs(lhs + gains["k_w"] * (w1 - out["w1d"])))
    report("max residual", worst, 1e-9)

    # 6. RK4 order
    print("6. RK4 order (error ratio for halved h should be ~16)")

    def scalar_run(h, T_end=5.0):
        f = lambda t, Y: [-Y[0] + math.sin(3.0 * t)]
        Y = [1.0]
        nst = round(T_end / h)
        for i in range(nst):
            Y = rk4_step(f, float(i) * h, Y, h)
        return Y[0]
    # exact: y' = -y + sin(3t), y(0)=1 -> y = (sin 3t - 3 cos 3t)/10 + (1 + 3/10) e^-t
    T_end = 5.0
    exact = (math.sin(3 * T_end) - 3 * math.cos(3 * T_end)) / 10.0 + 1.3 * math.exp(-T_end)
    errs = [abs(scalar_run(hh) - exact) for hh in (0.05, 0.025, 0.0125)]
    print("  scalar y'=-y+sin3t: errors %s, ratios %.2f %.2f"
          % (["%.3e" % e_ for e_ in errs], errs[0] / errs[1], errs[1] / errs[2]))
    if not (12 < errs[0] / errs[1] < 20 and 12 < errs[1] / errs[2] < 20):
        ok = False
        print("  FAIL")

    tau = make_disturbance({"surge": [{"kind": "sine", "amplitude": 5.0, "omega": 0.7, "phase": 0.1}],
                            "heave": [{"kind": "constant", "value": 2.0}],
                            "pitch": [{"kind": "sine", "amplitude": 1.0, "omega": 0.9, "phase": 0.0}]})
    X0 = [0.0, 0.0, 0.2, 0.3, -0.1, 0.05, 0.05, 0.02, 0.3]

    # horizon 1.6 s: u, v, r keep their signs (|u|u etc. are only C1 at 0, which would spoil
    # the asymptotic order of any one-step method)
    def plant_run(h, T_end=1.6):
        f = lambda t, Y: plant_rhs(p, Y, 120.0, -0.5, tau(t))
        Y = list(X0)
        for i in range(round(T_end / h)):
            Y = rk4_step(f, float(i) * h, Y, h)
        return Y
    Yref = plant_run(0.01 / 16)
    errs = []
    for hh in (0.04, 0.02, 0.01):
        Y = plant_run(hh)
        errs.append(max(abs(a - b) for a, b in zip(Y, Yref)))
    print("  plant (constant inputs, sine tau_d): errors %s, ratios %.2f %.2f"
          % (["%.3e" % e_ for e_ in errs], errs[0] / errs[1], errs[1] / errs[2]))
    if not (12 < errs[0] / errs[1] < 20 and 12 < errs[1] / errs[2] < 20):
        ok = False
        print("  FAIL")

    # 7-10: the first-principles plant (docs/model.md §11) and the full servo
    rnd2 = random.Random(777)
    prb = dict(p, model="rigid-body", hull_mass=180.0, bg=0.01)

    print("7. rigid-body plant: dE/dt == F u - damping power - w1 s_dot + tau . nu")
    worst = 0.0
    for _ in range(50):
        X = [0.0, 0.0, rnd2.uniform(-1, 1), rnd2.uniform(-1, 1), rnd2.uniform(-.5, .5),
             rnd2.uniform(-.5, .5), rnd2.uniform(-.1, .1), rnd2.uniform(-.2, .2),
             rnd2.uniform(-3, 3)]
        Fk = rnd2.uniform(0, 50)
        tau7 = [rnd2.uniform(-1, 1) for _ in range(3)]
        d = plant_rhs(prb, X, Fk, 0.0, tau7)
        _, _, th, u, v, r, s, sd, w1 = X
        m = prb["mass"]; g = prb["g"]; kr = prb["hull_mass"] * g * prb["bg"]
        ud, vd, rd, sdd = d[3], d[4], d[5], d[7]
        # E = 1/2 m11 u^2 + m u s_dot + 1/2 m s_dot^2 + 1/2 m22 v^2 + m s v r
        #     + 1/2 (m33 + m s^2) r^2 - m_h g bg cos(th) + m g s sin(th)
        dE = (prb["m11"] * u * ud + m * (ud * sd + u * sdd) + m * sd * sdd + prb["m22"] * v * vd
              + m * (sd * v * r + s * vd * r + s * v * rd) + prb["m33"] * r * rd
              + m * s * sd * r * r + m * s * s * r * rd + kr * math.sin(th) * r
              + m * g * (sd * math.sin(th) + s * math.cos(th) * r))
        damp = ((prb["x_u"] + prb["x_uu"] * abs(u)) * u * u + (prb["y_v"] + prb["y_vv"] * abs(v)) * v * v
                + (prb["n_r"] + prb["n_rr"] * abs(r)) * r * r)
        P = Fk * u - damp - w1 * sd + tau7[0] * u + tau7[1] * v + tau7[2] * r
        worst = max(worst, abs(dE - P) / max(1.0, abs(P)))
    report("max rel. residual", worst, 1e-12)

    print("8. full servo on the rigid-body plant (exact model): s_ddot == -k_d s_dot - k_p z_s"
          " - (w1 - w1d)/m, and eq. (23) with a_hull held")
    worst_s = worst_w = worst_fd = 0.0
    prb0 = dict(p, model="rigid-body")
    for _ in range(10):
        pc, gains, t, X = random_case("sine")
        pc = controller_params(p, {})
        gains["servo"] = "full"
        out = backstepping(pc, gains, {"f_min": -1e9, "f_max": 1e9}, X, refs["sine"](t))
        d = plant_rhs(prb0, X, out["F"], out["w1c"], (0.0, 0.0, 0.0))
        m = p["mass"]
        pred = -gains["k_d"] * X[7] - gains["k_p"] * (X[6] - out["s_c"]) - (X[8] - out["w1d"]) / m
        worst_s = max(worst_s, abs(d[7] - pred), abs(out["s_ddot_m"] - d[7]))
        a_h = out["a_hull"]

        def w1d_of(Y, s_c=out["s_c"], a_h=a_h):
            return m * (gains["k_d"] * Y[7] + Y[6] * Y[5] ** 2 + gains["k_p"] * (Y[6] - s_c) - a_h
                        - p["g"] * math.sin(Y[2]))
        f = lambda tt, Y: plant_rhs(prb0, Y, out["F"], out["w1c"], (0.0, 0.0, 0.0))
        def cd(eps):
            return (w1d_of(rk4_step(f, t, X, eps)) - w1d_of(rk4_step(f, t, X, -eps))) / (2 * eps)
        fd = (4.0 * cd(5e-4) - cd(1e-3)) / 3.0          # Richardson: O(eps^4)
        worst_fd = max(worst_fd, abs(fd - out["w1d_dot"]) / max(1.0, abs(fd)))
        lhs = (out["w1c"] - X[8]) / pc["lag"] - fd
        worst_w = max(worst_w, abs(lhs + gains["k_w"] * (X[8] - out["w1d"])))
    report("slot closed loop: max residual", worst_s, 1e-11)
    report("w1d_dot vs central FD of w1d along the plant: max rel. error", worst_fd, 1e-9)
    report("eq. (23) with the full servo (central FD of w1d): max residual", worst_w, 1e-9)

    print("9. RK4 order on the rigid-body plant")

    def plant_run_rb(h, T_end=1.6):
        f = lambda t, Y: plant_rhs(prb, Y, 120.0, -0.5, tau(t))
        Y = list(X0)
        for i in range(round(T_end / h)):
            Y = rk4_step(f, float(i) * h, Y, h)
        return Y
    Yref = plant_run_rb(0.01 / 16)
    errs = []
    for hh in (0.04, 0.02, 0.01):
        Y = plant_run_rb(hh)
        errs.append(max(abs(a - b) for a, b in zip(Y, Yref)))
    print("  rigid-body (constant inputs, sine tau_d, bg): errors %s, ratios %.2f %.2f"
          % (["%.3e" % e_ for e_ in errs], errs[0] / errs[1], errs[1] / errs[2]))
    if not (12 < errs[0] / errs[1] < 20 and 12 < errs[1] / errs[2] < 20):
        ok = False
        print("  FAIL")

    print("10. servo clamp, static balance against the restoring moment")
    e = abs(clamp_servo(5.0, 2.0) - 2.0) + abs(clamp_servo(-5.0, 2.0) + 2.0)
    e += abs(clamp_servo(1.5, 2.0) - 1.5) + abs(clamp_servo(-1e300, math.inf) + 1e300)
    report("clamp(w1c, -w1_max, w1_max)", e, 0.0)
    worst = 0.0
    for th in (-0.05, 0.02, 0.055):
        s_eq = -prb["hull_mass"] * prb["bg"] / prb["mass"] * math.tan(th)
        w1_eq = -prb["mass"] * prb["g"] * math.sin(th)
        d = plant_rhs(prb, [0.0, 0.0, th, 0.0, 0.0, 0.0, s_eq, 0.0, w1_eq], 0.0, w1_eq,
                      (0.0, 0.0, 0.0))
        worst = max(worst, max(abs(c_) for c_ in d))
    report("rigid-body at rest with s = -(m_h bg/m) tan(th), w1 = -m g sin(th): max |dX/dt|",
           worst, 1e-14)

    print("SELFCHECK", "PASSED" if ok else "FAILED")
    return 0 if ok else 1


def main(argv):
    if len(argv) == 2 and argv[1] == "--selfcheck":
        return selfcheck()
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1], "rb") as fh:
        sc = tomllib.load(fh)
    t0 = time.perf_counter()
    stats = {}
    guard_count = simulate(sc, argv[2], stats)
    dt = time.perf_counter() - t0
    msg = "%s: wrote %s in %.2f s" % (sc.get("name", argv[1]), argv[2], dt)
    if sc["controller"]["kind"] == "backstepping":
        msg += "; |A| guard acted on %d samples" % guard_count
    print(msg, file=sys.stderr)
    return 0 if stats["diverged"] is None else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
