"""The closed loop of mmauv written the way a control researcher would write it in numba.

Model, controller and simulation are those of "Tracking Control of Autonomous Underwater
Vehicles with Internal Moving Mass" as mmauv implements them (README, "The model as
implemented"; docs/model.md):

- plant: kinematics (1), dynamics (2) with the interaction forces (4) solved as the 2x2
  heave/pitch system, the point mass (19) and the servo lag (21);
- classic RK4 with step h, the controller sampled and held every control period;
- the backstepping controller of Section 2 (sigma, F = [1, 0] sigma of eq. (11), alpha, the
  analytic alpha_dot, s of eq. (14) saturated to the slot, the guard on |A|) and the point-mass
  servo of Section 3 (w1d of eq. (20), w1c after eq. (22));
- the paper-dive reference of Section 4, thrust saturation (Remark 1), the controller's own
  copy of the parameters with relative model errors, and a disturbance of one sine per channel
  (surge, heave, pitch), evaluated at every RK4 stage;
- the ends of the slot as mmauv models them: the impact is located inside the RK4 step by
  Illinois regula falsi on the step length (to 1e-13 m), the stop is inelastic (or has a
  restitution coefficient), and the mass rests at an end while its free acceleration
  s r^2 - w1/m pushes it outward, the hull then feeling m s r^2 in surge instead of w1;
- the per-run metrics of mmauv's summary (errors overall and after settle_time, max |s|,
  thrust range, saturated fractions, end-stop contacts and time at the stops, ...);
- a prange batch of runs for the Monte Carlo campaign.

Style: scalar float64 everywhere, the state a 9-tuple of floats (lives in registers), parameters
in tuples of floats, no Python objects and no allocation in the loop, fastmath off (IEEE, no
fused multiply-add), so the arithmetic is the same as mmauv's operation for operation; only sin
and cos come from a different library (the platform's libm here, the pure-Rust `libm` crate in
mmauv).

Import this module and call `simulate` / `campaign`; `python3 numba_loop.py` runs a smoke test.
"""

import math
import os
import sys

import numpy as np
from numba import njit, prange

# Which sin and cos: "platform" (math.sin / math.cos, the platform's libm: what a researcher
# writes, the timed default) or "msun" (msun.py, the algorithms of the Rust `libm` crate that
# mmauv uses: bit-identical results). Read once, at import.
SIN = os.environ.get("MMAUV_PEERS_SIN", "platform")
if SIN == "msun":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from msun import sin as _sin, cos as _cos, sincos as _sincos  # noqa: E402
elif SIN == "platform":
    @njit(inline="always")
    def _sin(x):
        return math.sin(x)

    @njit(inline="always")
    def _cos(x):
        return math.cos(x)

    @njit(inline="always")
    def _sincos(x):
        return math.sin(x), math.cos(x)
else:
    raise ImportError("MMAUV_PEERS_SIN must be 'platform' or 'msun', not %r" % SIN)

# --------------------------------------------------------------------------------------------
# Parameters (tuples of floats)
# --------------------------------------------------------------------------------------------

# Model tuple:  0 m11, 1 m22, 2 m33, 3 x_u, 4 x_uu, 5 y_v, 6 y_vv, 7 n_r, 8 n_rr, 9 g,
#              10 mass, 11 lag, 12 half slot l/2, 13 1/m11, 14 1/m22, 15 1/mass, 16 1/lag,
#              17 m11 - m22 (Munk), 18 mass g
# Gains tuple:  0 k_e, 1 k_z, 2 k_s, 3 k_d, 4 k_p, 5 k_w, 6 delta1, 7 delta2, 8 a_min
# Reference:    0 x0, 1 speed, 2 y0, 3 amplitude, 4 omega, 5 t_start      (paper dive)
# Disturbance:  (amplitude, omega, phase) of the surge, heave and pitch sines (9 floats)
# Simulation:   0 h, 1 substeps, 2 periods, 3 settle_time, 4 convergence band, 5 f_min,
#               6 f_max, 7 end stops (0/1), 8 restitution, 9 disturbance on (0/1)

FREE, UPPER, LOWER = 0, 1, -1
IMPACT_TOL = 1e-13
IMPACT_MAX_ITER = 100
MAX_BOUNCES = 16
MAX_EVENTS_PER_STEP = 4 * MAX_BOUNCES
REST_SPEED = 1e-4

# metrics of one run (columns of the array `simulate` and `campaign` return)
METRICS = ("status", "t_end", "max_abs_ex", "max_abs_ey", "rms_ex", "rms_ey", "max_abs_e1",
           "max_abs_e2", "max_abs_ex_settled", "max_abs_ey_settled", "rms_ex_settled",
           "rms_ey_settled", "max_abs_e1_settled", "max_abs_e2_settled", "final_ex", "final_ey",
           "t_converged", "max_abs_s", "f_min", "f_max", "frac_f_saturated", "frac_s_saturated",
           "end_stop_contacts", "time_at_stop", "a_guard_samples", "samples")
N_METRICS = len(METRICS)

# recorded columns (when a record array with rows is passed)
RECORD = ("t", "x", "y", "theta", "u", "v", "r", "s", "s_dot", "w1", "x_d", "y_d", "F", "s_c")

PARAM_KEYS = ("m11", "m22", "m33", "x_u", "x_uu", "y_v", "y_vv", "n_r", "n_rr")


@njit
def make_model(m11, m22, m33, x_u, x_uu, y_v, y_vv, n_r, n_rr, g, mass, lag, slot_length):
    return (m11, m22, m33, x_u, x_uu, y_v, y_vv, n_r, n_rr, g, mass, lag, 0.5 * slot_length,
            1.0 / m11, 1.0 / m22, 1.0 / mass, 1.0 / lag, m11 - m22, mass * g)


# --------------------------------------------------------------------------------------------
# Plant
# --------------------------------------------------------------------------------------------

@njit(inline="always")
def heave_pitch_accel(P, c, u, v, r, s, s_dot, tau_v, tau_r):
    """(v_dot, r_dot) from eq. (2) rows 2-3 with w2, w3 of eq. (4): the 2x2 system
    [[m22, m s], [m s, m33 + m s^2]] [v_dot, r_dot] = [rhs_v, rhs_r], solved in closed form."""
    m = P[10]
    ms = m * s
    two_m_sdot_r = 2.0 * m * s_dot * r
    rhs_v = -P[0] * u * r - (P[5] + P[6] * abs(v)) * v - two_m_sdot_r + tau_v
    rhs_r = (P[17] * u * v - (P[7] + P[8] * abs(r)) * r
             - s * (P[18] * c + m * u * r + two_m_sdot_r) + tau_r)
    a22 = P[2] + ms * s
    inv_det = 1.0 / (P[1] * a22 - ms * ms)
    return (a22 * rhs_v - ms * rhs_r) * inv_det, (P[1] * rhs_r - ms * rhs_v) * inv_det


@njit(inline="always")
def derivative(P, X, F, w1c, tau0, tau1, tau2, contact):
    """dX/dt, eqs. (1), (2), (4), (19), (21), with the slot contact mode."""
    x, y, th, u, v, r, s, s_dot, w1 = X
    sn, c = _sincos(th)
    v_dot, r_dot = heave_pitch_accel(P, c, u, v, r, s, s_dot, tau1, tau2)
    sr2 = s * r * r
    s_ddot = sr2 - w1 * P[15]                      # eq. (19)
    surge = w1
    if contact == UPPER and s_ddot > 0.0:          # held at +l/2: the stop takes the force
        s_ddot = 0.0
        surge = P[10] * sr2
    elif contact == LOWER and s_ddot < 0.0:
        s_ddot = 0.0
        surge = P[10] * sr2
    u_dot = (P[1] * v * r - (P[3] + P[4] * abs(u)) * u + F + surge + tau0) * P[13]
    return (c * u - sn * v, sn * u + c * v, r, u_dot, v_dot, r_dot, s_dot, s_ddot,
            (w1c - w1) * P[16])


@njit(inline="always")
def tau_d(D, on, t):
    if on:
        return (D[0] * _sin(D[1] * t + D[2]), D[3] * _sin(D[4] * t + D[5]),
                D[6] * _sin(D[7] * t + D[8]))
    return (0.0, 0.0, 0.0)


@njit(inline="always")
def axpy(X, a, K):
    return (X[0] + a * K[0], X[1] + a * K[1], X[2] + a * K[2], X[3] + a * K[3],
            X[4] + a * K[4], X[5] + a * K[5], X[6] + a * K[6], X[7] + a * K[7],
            X[8] + a * K[8])


@njit
def rk4(P, X, contact, F, w1c, D, don, t, h):
    """One classic RK4 step; stage times t, t + h/2, t + h/2, t + h."""
    half = 0.5 * h
    d = tau_d(D, don, t)
    k1 = derivative(P, X, F, w1c, d[0], d[1], d[2], contact)
    d = tau_d(D, don, t + half)
    k2 = derivative(P, axpy(X, half, k1), F, w1c, d[0], d[1], d[2], contact)
    d = tau_d(D, don, t + half)
    k3 = derivative(P, axpy(X, half, k2), F, w1c, d[0], d[1], d[2], contact)
    d = tau_d(D, don, t + h)
    k4 = derivative(P, axpy(X, h, k3), F, w1c, d[0], d[1], d[2], contact)
    w = h / 6.0
    return (X[0] + w * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]),
            X[1] + w * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]),
            X[2] + w * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2]),
            X[3] + w * (k1[3] + 2.0 * (k2[3] + k3[3]) + k4[3]),
            X[4] + w * (k1[4] + 2.0 * (k2[4] + k3[4]) + k4[4]),
            X[5] + w * (k1[5] + 2.0 * (k2[5] + k3[5]) + k4[5]),
            X[6] + w * (k1[6] + 2.0 * (k2[6] + k3[6]) + k4[6]),
            X[7] + w * (k1[7] + 2.0 * (k2[7] + k3[7]) + k4[7]),
            X[8] + w * (k1[8] + 2.0 * (k2[8] + k3[8]) + k4[8]))


@njit
def locate_impact(P, X, contact, side, s_end, F, w1c, D, don, t, h):
    """Step length tau in [0, h] after which the RK4 solution reaches s = side l/2 (Illinois
    regula falsi on g(tau) = side s(tau) - l/2)."""
    half = P[12]
    a = 0.0
    fa = side * X[6] - half
    if fa >= 0.0:
        return 0.0
    b = h
    fb = side * s_end - half
    c = b
    last = 0
    for _ in range(IMPACT_MAX_ITER):
        c = (a * fb - b * fa) / (fb - fa)
        fc = side * rk4(P, X, contact, F, w1c, D, don, t, c)[6] - half
        if abs(fc) <= IMPACT_TOL:
            break
        if fc > 0.0:
            b = c
            fb = fc
            if last < 0:
                fa *= 0.5
            last = -1
        else:
            a = c
            fa = fc
            if last > 0:
                fb *= 0.5
            last = 1
    return c


@njit
def plant_step(P, X, contact, F, w1c, D, don, t, h, stops, restitution):
    """Advance X by h from t with the inputs held, handling the ends of the slot.
    Returns (X, contact, impacts, time at a stop)."""
    if not stops:
        return rk4(P, X, FREE, F, w1c, D, don, t, h), FREE, 0, 0.0
    half = P[12]
    contacts = 0
    at_stop = 0.0
    t0 = t
    remaining = h
    for _ in range(MAX_EVENTS_PER_STEP):
        nxt = rk4(P, X, contact, F, w1c, D, don, t0, remaining)
        side = 0.0
        if contact == UPPER:
            if nxt[6] < -half:
                side = -1.0
        elif contact == LOWER:
            if nxt[6] > half:
                side = 1.0
        elif nxt[6] > half:
            side = 1.0
        elif nxt[6] < -half:
            side = -1.0
        if side == 0.0:
            if contact != FREE:
                at_stop += remaining
                if nxt[6] != X[6] or nxt[7] != 0.0:
                    contact = FREE
            return nxt, contact, contacts, at_stop
        tau = locate_impact(P, X, contact, side, nxt[6], F, w1c, D, don, t0, remaining)
        hit = rk4(P, X, contact, F, w1c, D, don, t0, tau)
        contacts += 1
        e = 0.0 if contacts > MAX_BOUNCES else restitution
        s_dot = hit[7] * -e
        contact = FREE
        if abs(s_dot) <= REST_SPEED:
            s_dot = 0.0
            contact = UPPER if side > 0.0 else LOWER
        X = (hit[0], hit[1], hit[2], hit[3], hit[4], hit[5], side * half, s_dot, hit[8])
        t0 += tau
        remaining -= tau
        if remaining <= 0.0:
            return X, contact, contacts, at_stop
    at_stop += remaining
    return X, contact, contacts, at_stop


# --------------------------------------------------------------------------------------------
# Reference and controller
# --------------------------------------------------------------------------------------------

@njit(inline="always")
def paper_dive(R, t):
    """(x_d, y_d, x_d', y_d', x_d'', y_d'') of Section 4."""
    xd = R[0] + R[1] * t
    tau = t - R[5]
    if tau <= 0.0:
        return xd, R[2], R[1], 0.0, 0.0, 0.0
    if tau <= math.pi / R[4]:
        a = R[3]
        w = R[4]
        ph = w * tau
        return (xd, R[2] - a * (1.0 - _cos(ph)), R[1], -a * w * _sin(ph), 0.0,
                -a * w * w * _cos(ph))
    return xd, R[2] - 2.0 * R[3], R[1], 0.0, 0.0, 0.0


@njit
def backstepping(C, G, X, ref):
    """One controller sample on the controller's model C (its copy of the parameters).
    Returns (F_raw, w1c, e1, e2, s_raw, s_c, A guarded, V3)."""
    x, y, th, u, v, r, s, s_dot, w1 = X
    qx, qy, qx_d, qy_d, qx_dd, qy_dd = ref
    k_e, k_z, k_s, k_d, k_p, k_w, d1, d2, a_min = G
    m = C[10]
    sn, cs = _sincos(th)
    # e_q = R^T (q - q_d), gamma = R^T q_d_dot, z2 = nu + k_e M^-1 e_q - delta
    ex = x - qx
    ey = y - qy
    e1 = cs * ex + sn * ey
    e2 = -sn * ex + cs * ey
    g1 = cs * qx_d + sn * qy_d
    g2 = -sn * qx_d + cs * qy_d
    z21 = u + k_e * e1 * C[13] - d1
    z22 = v + k_e * e2 * C[14] - d2
    # the controller's model, no tau_d: w2 of eq. (4) and A
    v_dot, r_dot = heave_pitch_accel(C, cs, u, v, r, s, s_dot, 0.0, 0.0)
    w2 = -m * (2.0 * s_dot * r + s * r_dot)
    A = m * (C[9] * cs + v_dot + u * r)
    guarded = abs(A) < a_min
    if guarded:
        A = -a_min if A < 0.0 else a_min
    # sigma = B^-1 (-h - M^-1 e_q - k_z M^-1 z2), h of eq. (9)
    h1 = -(C[3] + C[4] * abs(u)) * u + w1 + k_e * (u - g1)
    h2 = -(C[5] + C[6] * abs(v)) * v + w2 + k_e * (v - g2)
    c1 = -h1 - (e1 + k_z * z21) * C[13]
    c2 = -h2 - (e2 + k_z * z22) * C[14]
    b_inv_22 = -1.0 / (C[0] * d1)
    alpha = b_inv_22 * c2
    f_raw = c1 - C[1] * d2 * alpha                 # eq. (11)
    z3 = r - alpha
    # alpha_dot by the chain rule along the design model (w held)
    e2_dot = -e1 * r + v - g2
    g2_dot = -g1 * r + (-sn * qx_dd + cs * qy_dd)
    h2_dot = -(C[5] + 2.0 * C[6] * abs(v)) * v_dot + k_e * (v_dot - g2_dot)
    z22_dot = v_dot + k_e * e2_dot * C[14]
    c2_dot = -h2_dot - (e2_dot + k_z * z22_dot) * C[14]
    alpha_dot = b_inv_22 * c2_dot
    # eq. (14), saturated to the slot
    hh1 = C[17] * u * v - (C[7] + C[8] * abs(r)) * r + s * w2
    cross = C[0] * C[1] * (d1 * z22 - d2 * z21)
    s_raw = (hh1 - C[2] * alpha_dot - cross + k_s * z3) / A
    half = C[12]
    s_c = s_raw
    if s_raw < -half:
        s_c = -half
    elif s_raw > half:
        s_c = half
    # point-mass servo: w1d of eq. (20), w1c after eq. (22)
    lag = C[11]
    w1d = m * (k_d * s_dot + s * r * r + k_p * (s - s_c))
    r2 = r * r
    s_ddot = s * r2 - w1 * C[15]
    w1d_dot = m * (k_d * s_ddot + s_dot * r2 + 2.0 * s * r * r_dot + k_p * s_dot)
    w1c = w1 + lag * w1d_dot - k_w * lag * (w1 - w1d)
    V3 = (0.5 * (e1 * e1 + e2 * e2) + 0.5 * ((C[0] * z21) ** 2 + (C[1] * z22) ** 2)
          + 0.5 * C[2] * z3 * z3)
    return f_raw, w1c, e1, e2, s_raw, s_c, guarded, V3


# --------------------------------------------------------------------------------------------
# The closed loop
# --------------------------------------------------------------------------------------------

@njit
def diverged(X, slot_length):
    for i in range(9):
        if not math.isfinite(X[i]):
            return True
    return (abs(X[0]) > 1e6 or abs(X[1]) > 1e6 or abs(X[3]) > 100.0 or abs(X[4]) > 100.0
            or abs(X[5]) > 100.0 or abs(X[6]) > 1e3 * slot_length or abs(X[7]) > 1e3
            or abs(X[8]) > 1e7)


@njit
def simulate(P, C, G, R, D, S, X0, out, rec):
    """One run. P plant model, C controller model, G gains, R reference, D disturbance,
    S simulation settings, X0 initial 9-tuple; writes the metrics into `out` (N_METRICS) and,
    if `rec` has rows, one row per control sample (columns RECORD)."""
    h = S[0]
    substeps = int(S[1])
    periods = int(S[2])
    settle = S[3]
    band = S[4]
    f_min = S[5]
    f_max = S[6]
    stops = S[7] != 0.0
    restitution = S[8]
    don = S[9] != 0.0
    slot_length = 2.0 * P[12]
    recording = rec.shape[0] > 0
    X = X0
    contact = FREE
    contacts = 0
    at_stop = 0.0
    # metrics
    n_all = 0
    n_set = 0
    mx_all = my_all = sx_all = sy_all = m1_all = m2_all = 0.0
    mx_set = my_set = sx_set = sy_set = m1_set = m2_set = 0.0
    last_ex = last_ey = np.nan
    conv_since = np.nan
    max_s = 0.0
    f_lo = np.inf
    f_hi = -np.inf
    f_sat = s_sat = a_guard = 0
    status = 0.0
    t_end = 0.0
    for k in range(periods + 1):
        first = k * substeps
        t = float(first) * h
        ref = paper_dive(R, t)
        f_raw, w1c, e1, e2, s_raw, s_c, guarded, V3 = backstepping(C, G, X, ref)
        F = f_raw
        if F < f_min:
            F = f_min
        elif F > f_max:
            F = f_max
        # record the sample
        ex = X[0] - ref[0]
        ey = X[1] - ref[1]
        n_all += 1
        mx_all = max(mx_all, abs(ex))
        my_all = max(my_all, abs(ey))
        sx_all += ex * ex
        sy_all += ey * ey
        m1_all = max(m1_all, abs(e1))
        m2_all = max(m2_all, abs(e2))
        if t > settle:
            n_set += 1
            mx_set = max(mx_set, abs(ex))
            my_set = max(my_set, abs(ey))
            sx_set += ex * ex
            sy_set += ey * ey
            m1_set = max(m1_set, abs(e1))
            m2_set = max(m2_set, abs(e2))
        last_ex = ex
        last_ey = ey
        if abs(ex) <= band and abs(ey) <= band:
            if math.isnan(conv_since):
                conv_since = t
        else:
            conv_since = np.nan
        max_s = max(max_s, abs(X[6]))
        f_lo = min(f_lo, F)
        f_hi = max(f_hi, F)
        if F != f_raw:
            f_sat += 1
        if s_c != s_raw:
            s_sat += 1
        if guarded:
            a_guard += 1
        if recording:
            row = rec[k]
            row[0] = t
            for i in range(9):
                row[1 + i] = X[i]
            row[10] = ref[0]
            row[11] = ref[1]
            row[12] = F
            row[13] = s_c
        t_end = t
        if k == periods:
            break
        bad = False
        for j in range(substeps):
            step = first + j
            X, contact, nc, ts = plant_step(P, X, contact, F, w1c, D, don, float(step) * h, h,
                                            stops, restitution)
            contacts += nc
            at_stop += ts
            if diverged(X, slot_length):
                bad = True
                break
        if bad:
            status = 1.0
            break
    n = float(max(n_all, 1))
    out[0] = status
    out[1] = t_end
    out[2] = mx_all
    out[3] = my_all
    out[4] = math.sqrt(sx_all / n_all)
    out[5] = math.sqrt(sy_all / n_all)
    out[6] = m1_all
    out[7] = m2_all
    if n_set > 0:
        out[8] = mx_set
        out[9] = my_set
        out[10] = math.sqrt(sx_set / n_set)
        out[11] = math.sqrt(sy_set / n_set)
        out[12] = m1_set
        out[13] = m2_set
    else:
        for i in range(8, 14):
            out[i] = np.nan
    out[14] = last_ex
    out[15] = last_ey
    out[16] = np.nan if status != 0.0 else conv_since
    out[17] = max_s
    out[18] = f_lo
    out[19] = f_hi
    out[20] = f_sat / n
    out[21] = s_sat / n
    out[22] = contacts
    out[23] = at_stop
    out[24] = a_guard
    out[25] = n_all


@njit(parallel=True)
def campaign(plant_raw, G, R, amp_omega, S, X0, errors, phases):
    """Monte Carlo batch: run i uses the controller's parameters plant_raw[j] * (1 +
    errors[i, j]) for the nine vehicle parameters (PARAM_KEYS; g, mass, lag exact) and the
    disturbance phases phases[i, 0:3]. plant_raw = (m11, ..., n_rr, g, mass, lag, slot_length);
    amp_omega = (a_surge, w_surge, a_heave, w_heave, a_pitch, w_pitch). Returns the metrics,
    one row per run."""
    n = errors.shape[0]
    out = np.empty((n, N_METRICS))
    p = plant_raw
    P = make_model(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11],
                   p[12])
    no_rec = np.empty((0, len(RECORD)))
    for i in prange(n):
        e = errors[i]
        C = make_model(p[0] * (1.0 + e[0]), p[1] * (1.0 + e[1]), p[2] * (1.0 + e[2]),
                       p[3] * (1.0 + e[3]), p[4] * (1.0 + e[4]), p[5] * (1.0 + e[5]),
                       p[6] * (1.0 + e[6]), p[7] * (1.0 + e[7]), p[8] * (1.0 + e[8]),
                       p[9], p[10], p[11], p[12])
        D = (amp_omega[0], amp_omega[1], phases[i, 0], amp_omega[2], amp_omega[3],
             phases[i, 1], amp_omega[4], amp_omega[5], phases[i, 2])
        simulate(P, C, G, R, D, S, X0, out[i], no_rec)
    return out


# --------------------------------------------------------------------------------------------
# Python-side set-up from mmauv scenario TOML (the presets, `mmauv show NAME`)
# --------------------------------------------------------------------------------------------

def setup(sc, model_error=None, phases=None, end_stops=None):
    """Tuples for `simulate` from a parsed mmauv scenario (paper-dive reference, backstepping,
    at most one sine per disturbance channel). model_error: dict overriding the scenario's;
    phases: 3 phases overriding the scenario's; end_stops: bool overriding the scenario's."""
    veh, mm, sim = sc["vehicle"], sc["moving_mass"], sc["simulation"]
    ctl, tr = sc["controller"], sc["trajectory"]
    assert tr["kind"] == "paper-dive" and ctl["kind"] == "backstepping"
    assert ctl.get("alpha_dot", "analytic") == "analytic"
    keys = PARAM_KEYS + ("g",)
    raw = tuple(float(veh[k]) for k in keys) + (float(mm["mass"]), float(mm["lag"]),
                                                 float(mm["slot_length"]))
    P = make_model(*raw)
    me = dict(ctl.get("model_error", {}))
    if model_error is not None:
        me.update(model_error)
    ctl_raw = tuple(v * (1.0 + float(me.get(k, 0.0)))
                    for k, v in zip(keys + ("mass", "lag"), raw[:12])) + (raw[12],)
    C = make_model(*ctl_raw)
    G = tuple(float(ctl[k]) for k in ("k_e", "k_z", "k_s", "k_d", "k_p", "k_w")) + (
        float(ctl["delta"][0]), float(ctl["delta"][1]), float(ctl["a_min"]))
    R = tuple(float(tr[k]) for k in ("x0", "speed", "y0", "amplitude", "omega", "t_start"))
    dist = sc.get("disturbance", {})
    D = []
    on = False
    for i, ch in enumerate(("surge", "heave", "pitch")):
        terms = dist.get(ch, [])
        assert len(terms) <= 1 and all(t["kind"] == "sine" for t in terms)
        if terms:
            on = True
            ph = float(terms[0].get("phase", 0.0)) if phases is None else float(phases[i])
            D += [float(terms[0]["amplitude"]), float(terms[0]["omega"]), ph]
        else:
            D += [0.0, 0.0, 0.0]
    h = float(sim["step"])
    substeps = round(float(sim["control_period"]) / h)
    periods = round(float(sim["duration"]) / float(sim["control_period"]))
    stops = bool(mm.get("end_stops", True)) if end_stops is None else bool(end_stops)
    th = sc["thruster"]
    S = (h, float(substeps), float(periods), float(sim["settle_time"]),
         float(sim["convergence_band"]), float(th["f_min"]), float(th["f_max"]),
         1.0 if stops else 0.0, float(mm.get("restitution", 0.0)), 1.0 if on else 0.0)
    ini = sc["initial"]
    X0 = tuple(float(ini[k]) for k in ("x", "y", "theta", "u", "v", "r", "s", "s_dot", "w1"))
    return P, C, G, R, tuple(D), S, X0, raw


def run(sc, record=False, **kw):
    """One run of a scenario: (metrics dict, record array or None)."""
    P, C, G, R, D, S, X0, _ = setup(sc, **kw)
    out = np.empty(N_METRICS)
    rec = np.empty((int(S[2]) + 1 if record else 0, len(RECORD)))
    simulate(P, C, G, R, D, S, X0, out, rec)
    return dict(zip(METRICS, out)), (rec if record else None)


def campaign_args(sc, errors, phases):
    """Arguments of `campaign` for the base scenario sc and per-run draws."""
    P, C, G, R, D, S, X0, raw = setup(sc)
    amp_omega = (D[0], D[1], D[3], D[4], D[6], D[7])
    return (raw, G, R, amp_omega, S, X0, np.ascontiguousarray(errors, dtype=np.float64),
            np.ascontiguousarray(phases, dtype=np.float64))


def draws(n, seed=1):
    """Model errors uniform in +-5% for the nine vehicle parameters, phases uniform in
    [0, 2 pi], from a seeded numpy generator."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-0.05, 0.05, (n, 9)), rng.uniform(0.0, 2.0 * math.pi, (n, 3))


if __name__ == "__main__":
    import subprocess
    import sys
    import time
    import tomllib
    exe = sys.argv[1] if len(sys.argv) > 1 else "mmauv"
    sc = tomllib.loads(subprocess.run([exe, "show", "paper-nominal"], check=True,
                                      capture_output=True, text=True).stdout)
    t0 = time.perf_counter()
    m, _ = run(sc)
    print("compile + first run %.2f s" % (time.perf_counter() - t0))
    t0 = time.perf_counter()
    m, _ = run(sc)
    print("second run %.2f ms" % (1e3 * (time.perf_counter() - t0)))
    for k, v in m.items():
        print("  %-20s %r" % (k, v))
