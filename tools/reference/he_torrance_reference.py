#!/usr/bin/env python3
"""40-digit references for the He-Torrance directional-diffuse BRDF (multifilm, issue 16 item 5).

What it computes
----------------
rho_dd = |F(theta_b)|^2 G S D / (pi c_l c_i) of a rough interface under a transparent medium
(He, Torrance, Sillion, Greenberg 1991, as pinned down in multifilm's issue 5 and docs/rough.md),
for a bare rough substrate in air (so k_d = rho_dd in every diffuse form), with mpmath at 50
significant digits, printed to 40:

  n = index of medium N, lambda_N = lambda / n, k = 2 pi / lambda_N;
  S1(theta) = [1 - erfc(a)/2] / [Lambda(a) + 1], a = tau cot(theta) / (2 sigma0),
  Lambda(a) = [exp(-a^2) / (sqrt(pi) a) - erfc(a)] / 2;  K = tan(theta) erfc(a);
  z0 / sigma0 = u with u exp(u^2/2) = b, b = (K_l + K_i) / (4 sqrt(pi/2)), i.e. u^2 = W(b^2)
  (Lambert W, principal branch);  sigma = sigma0 / sqrt(1 + u^2);
  h_z = c_l + c_i,  |h_xy|^2 = s_l^2 + s_i^2 + 2 s_l s_i cos(phi) (the mirror direction at
  phi = 180 deg), g = (k sigma h_z)^2, A = k^2 |h_xy|^2 tau^2 / 4;
  D = (pi^2 tau^2 / (4 lambda_N^2)) sum_{m>=1} g^m exp(-g) / (m! m) exp(-A/m);
  G = (|h|^2 / h_z)^2, S = S1(theta_l) S1(theta_i), cos(theta_b) = |h| / 2;
  |F|^2 = (|r_s|^2 + |r_p|^2) / 2 from medium N into the substrate at theta_b.

The directions are given in one of two ways, each used exactly as written (no rounding):
  "cos": the f64 values of cos(theta_l), cos(theta_i) and cos(phi) (what RoughSample::kd takes);
  "deg": the f64 values of the angles in degrees (what RoughSample::kd_degrees takes).

Input sensitivity
-----------------
For each case the script also prints "spread": the largest relative change of rho_dd when any
one input (each cosine or angle, sigma0, tau, lambda, n, and the substrate index's n and k) moves
by one ulp of its f64 value either way: what the rounding of the inputs explains, the floor no
f64 implementation can beat in general.

How to run
----------
    python3 tools/reference/he_torrance_reference.py > tests/data/he_torrance_reference.rs
Needs python3 with mpmath (tested with 1.3.0). Deterministic; prints Rust source.
"""

import math
import sys

import mpmath
from mpmath import mp, mpc, mpf

DIGITS = 50
OUT_DIGITS = 40


def ulp(x):
    return math.ulp(x)


def branch_sqrt(z):
    w = mpmath.sqrt(z)
    if w.imag < 0 or (w.imag == 0 and w.real < 0):
        w = -w
    return w


def s1_and_k(c, s, sigma0, tau):
    """S1 and K of one direction (cosine c, sine s in medium N)."""
    if sigma0 == 0 or s == 0:
        return mpf(1), mpf(0)
    a = tau * c / (2 * sigma0 * s)
    e = mpmath.erfc(a)
    lam = (mpmath.exp(-a * a) / (mpmath.sqrt(mp.pi) * a) - e) / 2
    return (1 - e / 2) / (lam + 1), s / c * e


def fresnel_unpolarized(n, n_sub, cb):
    sb2 = 1 - cb * cb
    q1 = n * cb
    q2 = branch_sqrt(n_sub * n_sub - n * n * sb2)
    rs = (q1 - q2) / (q1 + q2)
    y1, y2 = q1 / (n * n), q2 / (n_sub * n_sub)
    rp = (y1 - y2) / (y1 + y2)
    return (abs(rs) ** 2 + abs(rp) ** 2) / 2


def series(g, a):
    """sum_{m>=1} g^m e^-g / (m! m) e^(-a/m), summed until the terms are below 1e-60 of the sum."""
    total = mpf(0)
    m = 1
    term_g = g * mpmath.exp(-g)  # g^m e^-g / m!
    peak_passed = False
    while True:
        t = term_g / m * mpmath.exp(-a / m)
        total += t
        if m > g and t < total * mpf(10) ** -60:
            break
        m += 1
        term_g = term_g * g / m
    return total


def rho_dd(cl, ci, cos_phi, sigma0, tau, wavelength, n, n_sub):
    """All inputs mp numbers; cos_phi may be given as such."""
    sl = mpmath.sqrt(1 - cl * cl)
    si = mpmath.sqrt(1 - ci * ci)
    lambda_n = wavelength / n
    k = 2 * mp.pi / lambda_n
    s1l, kl = s1_and_k(cl, sl, sigma0, tau)
    s1i, ki = s1_and_k(ci, si, sigma0, tau)
    b = (kl + ki) / (4 * mpmath.sqrt(mp.pi / 2))
    u2 = mpmath.lambertw(b * b).real if b > 0 else mpf(0)
    sigma = sigma0 / mpmath.sqrt(1 + u2)
    hz = cl + ci
    hxy2 = sl * sl + si * si + 2 * sl * si * cos_phi
    g = (k * sigma * hz) ** 2
    a = k * k * hxy2 * tau * tau / 4
    d = mp.pi ** 2 * tau * tau / (4 * lambda_n * lambda_n) * series(g, a)
    h2 = hxy2 + hz * hz
    geometry = (h2 / hz) ** 2
    cb = mpmath.sqrt(h2) / 2
    f = fresnel_unpolarized(n, n_sub, cb)
    return f * geometry * s1l * s1i * d / (mp.pi * cl * ci)


def evaluate(kind, x, params):
    """rho_dd with directions x = (light, view, azimuth) as cosines or degrees (f64 values)."""
    sigma0, tau, wavelength, n, nsub_re, nsub_im = [mpf(p) for p in params]
    n_sub = mpc(nsub_re, nsub_im)
    if kind == "cos":
        cl, ci, cphi = [mpf(v) for v in x]
    else:
        rad = [mpf(v) * mp.pi / 180 for v in x]
        cl, ci = mpmath.cos(rad[0]), mpmath.cos(rad[1])
        # cos(phi) written as -1 + 2 sin^2((180 deg - phi)/2) keeps every digit near the mirror.
        cphi = -1 + 2 * mpmath.sin((mp.pi - rad[2]) / 2) ** 2
    return rho_dd(cl, ci, cphi, sigma0, tau, wavelength, n, n_sub)


def spread(kind, x, params):
    base = evaluate(kind, x, params)
    worst = mpf(0)
    values = list(x) + list(params)
    for i, v in enumerate(values):
        if v == 0:
            continue
        for sign in (-1, 1):
            moved = list(values)
            moved[i] = v + sign * ulp(v)
            if kind == "cos" and i < 3 and abs(moved[i]) > 1:
                continue
            r = evaluate(kind, moved[:3], moved[3:])
            worst = max(worst, abs(r / base - 1))
    return base, worst


# Bare aluminium (1.0 + 6.9i) in air at 550 nm, sigma0 = 25 nm, tau = 1 mm: views within 0.01
# degree of the mirror direction, in polar angle and in azimuth, and at the mirror itself.
PARAMS = (25.0, 1e6, 550.0, 1.0, 1.0, 6.9)
DEG_CASES = [
    (0.0, 0.01, 180.0),
    (30.0, 30.01, 180.0),
    (30.0, 30.0, 179.99),
    (30.0, 29.995, 179.995),
    (60.0, 60.01, 180.0),
    (60.0, 60.0, 179.99),
    (60.0, 60.0, 180.0),
    (80.0, 80.0, 179.99),
    (45.0, 45.001, 179.999),
]
# A second surface: sigma0 = 25 nm, tau = 300 nm (the paper's), ordinary directions.
PARAMS_PAPER = (25.0, 300.0, 550.0, 1.0, 1.0, 6.9)
DEG_CASES_PAPER = [(30.0, 30.0, 180.0), (0.0, 45.0, 90.0), (70.0, 20.0, 10.0)]


def rust_f64(x):
    return repr(float(x))


def main():
    mp.dps = DIGITS
    out = sys.stdout
    out.write("// Generated by tools/reference/he_torrance_reference.py (mpmath, 50 digits). Do not edit.\n")
    out.write("// (kind, [light, view, azimuth] as cosines or degrees, [sigma0_nm, tau_nm, wavelength_nm,\n")
    out.write("// n_above, n_substrate re, im], rho_dd in 1/sr to 40 digits, input spread (relative)).\n")
    out.write("pub type Case = (&'static str, [f64; 3], [f64; 6], &'static str, f64);\n")
    out.write("#[rustfmt::skip]\n")
    out.write("pub const HE_TORRANCE_REFERENCE: &[Case] = &[\n")
    for params, cases in ((PARAMS, DEG_CASES), (PARAMS_PAPER, DEG_CASES_PAPER)):
        for deg in cases:
            cos = tuple(math.cos(math.radians(d)) for d in deg)
            for kind, x in (("deg", deg), ("cos", cos)):
                value, sp = spread(kind, x, params)
                xs = ", ".join(rust_f64(v) for v in x)
                ps = ", ".join(rust_f64(v) for v in params)
                out.write(
                    f'    ("{kind}", [{xs}], [{ps}], "{mpmath.nstr(value, OUT_DIGITS)}", {float(sp):.3e}),\n'
                )
    out.write("];\n")


if __name__ == "__main__":
    main()
