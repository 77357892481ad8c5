"""sin and cos of FreeBSD's msun (as in musl and in the pure-Rust `libm` crate that mmauv uses),
ported to numba, so that the numba loop can compute bit for bit what mmauv computes.

Only the arguments below 2^20 pi/2 (about 1.6e6) are reduced as msun does it (the Cody-Waite
reduction of `__rem_pio2`, up to three rounds); beyond that the platform's math.sin / math.cos
are used (the Payne-Hanek path `__rem_pio2_large` is not ported: the closed loop never gets
there, its arguments are the pitch angle and omega t + phase <= 60 rad).
"""

import math

from llvmlite import ir
from numba import njit, types
from numba.core.extending import intrinsic


@intrinsic
def _bits(typingctx, x):
    """The IEEE 754 bits of a float64, as an int64."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


S1 = -1.66666666666666324348e-01
S2 = 8.33333333332248946124e-03
S3 = -1.98412698298579493134e-04
S4 = 2.75573137070700676789e-06
S5 = -2.50507602534068634195e-08
S6 = 1.58969099521155010221e-10

C1 = 4.16666666666666019037e-02
C2 = -1.38888888888741095749e-03
C3 = 2.48015872894767294178e-05
C4 = -2.75573143513906633035e-07
C5 = 2.08757232129817482790e-09
C6 = -1.13596475577881948265e-11

TO_INT = 1.5 / 2.2204460492503131e-16
INV_PIO2 = 6.36619772367581382433e-01
PIO2_1 = 1.57079632673412561417e+00
PIO2_1T = 6.07710050650619224932e-11
PIO2_2 = 6.07710050630396597660e-11
PIO2_2T = 2.02226624879595063154e-21
PIO2_3 = 2.02226624871116645580e-21
PIO2_3T = 8.47842766036889956997e-32


@njit(inline="always")
def k_sin(x, y, iy):
    z = x * x
    w = z * z
    r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
    v = z * x
    if iy == 0:
        return x + v * (S1 + z * r)
    return x - ((z * (0.5 * y - v * r) - y) - v * S1)


@njit(inline="always")
def k_cos(x, y):
    z = x * x
    w = z * z
    r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@njit
def _medium(x, ix):
    tmp = x * INV_PIO2 + TO_INT
    f_n = tmp - TO_INT
    n = int(f_n)
    r = x - f_n * PIO2_1
    w = f_n * PIO2_1T
    y0 = r - w
    ey = (_bits(y0) >> 52) & 0x7ff
    ex = ix >> 20
    if ex - ey > 16:
        t = r
        w = f_n * PIO2_2
        r = t - w
        w = f_n * PIO2_2T - ((t - r) - w)
        y0 = r - w
        ey = (_bits(y0) >> 52) & 0x7ff
        if ex - ey > 49:
            t = r
            w = f_n * PIO2_3
            r = t - w
            w = f_n * PIO2_3T - ((t - r) - w)
            y0 = r - w
    y1 = (r - y0) - w
    return n, y0, y1


@njit
def rem_pio2(x, ix):
    """(n, y0, y1) with x = n pi/2 + y0 + y1, for |x| ~> pi/4 and ix < 0x413921fb."""
    neg = x < 0.0
    if ix <= 0x400f6a7a:
        if (ix & 0xfffff) == 0x921fb:
            return _medium(x, ix)
        if ix <= 0x4002d97c:
            if not neg:
                z = x - PIO2_1
                y0 = z - PIO2_1T
                return 1, y0, (z - y0) - PIO2_1T
            z = x + PIO2_1
            y0 = z + PIO2_1T
            return -1, y0, (z - y0) + PIO2_1T
        if not neg:
            z = x - 2.0 * PIO2_1
            y0 = z - 2.0 * PIO2_1T
            return 2, y0, (z - y0) - 2.0 * PIO2_1T
        z = x + 2.0 * PIO2_1
        y0 = z + 2.0 * PIO2_1T
        return -2, y0, (z - y0) + 2.0 * PIO2_1T
    if ix <= 0x401c463b:
        if ix <= 0x4015fdbc:
            if ix == 0x4012d97c:
                return _medium(x, ix)
            if not neg:
                z = x - 3.0 * PIO2_1
                y0 = z - 3.0 * PIO2_1T
                return 3, y0, (z - y0) - 3.0 * PIO2_1T
            z = x + 3.0 * PIO2_1
            y0 = z + 3.0 * PIO2_1T
            return -3, y0, (z - y0) + 3.0 * PIO2_1T
        if ix == 0x401921fb:
            return _medium(x, ix)
        if not neg:
            z = x - 4.0 * PIO2_1
            y0 = z - 4.0 * PIO2_1T
            return 4, y0, (z - y0) - 4.0 * PIO2_1T
        z = x + 4.0 * PIO2_1
        y0 = z + 4.0 * PIO2_1T
        return -4, y0, (z - y0) + 4.0 * PIO2_1T
    return _medium(x, ix)


@njit
def sin(x):
    ix = (_bits(x) >> 32) & 0x7fffffff
    if ix <= 0x3fe921fb:
        if ix < 0x3e500000:
            return x
        return k_sin(x, 0.0, 0)
    if ix >= 0x413921fb:          # large, inf or nan: not ported
        return math.sin(x)
    n, y0, y1 = rem_pio2(x, ix)
    q = n & 3
    if q == 0:
        return k_sin(y0, y1, 1)
    if q == 1:
        return k_cos(y0, y1)
    if q == 2:
        return -k_sin(y0, y1, 1)
    return -k_cos(y0, y1)


@njit
def cos(x):
    ix = (_bits(x) >> 32) & 0x7fffffff
    if ix <= 0x3fe921fb:
        if ix < 0x3e46a09e:
            return 1.0
        return k_cos(x, 0.0)
    if ix >= 0x413921fb:
        return math.cos(x)
    n, y0, y1 = rem_pio2(x, ix)
    q = n & 3
    if q == 0:
        return k_cos(y0, y1)
    if q == 1:
        return -k_sin(y0, y1, 1)
    if q == 2:
        return -k_cos(y0, y1)
    return k_sin(y0, y1, 1)


@njit
def sincos(x):
    """(sin x, cos x) with one argument reduction, as msun's sincos."""
    ix = (_bits(x) >> 32) & 0x7fffffff
    if ix <= 0x3fe921fb:
        if ix < 0x3e46a09e:
            return x, 1.0
        return k_sin(x, 0.0, 0), k_cos(x, 0.0)
    if ix >= 0x413921fb:
        return math.sin(x), math.cos(x)
    n, y0, y1 = rem_pio2(x, ix)
    s = k_sin(y0, y1, 1)
    c = k_cos(y0, y1)
    q = n & 3
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s
