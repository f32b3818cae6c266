#!/usr/bin/env python3
"""High-precision reference values for multilayer thin-film optics (multifilm, issue 2).

What it computes
----------------
For each case (ambient index n0, layers [n, k, d_nm] from the ambient side down, substrate
[n, k], cos_theta in the ambient medium, vacuum wavelength in nm) it computes the complex
reflection and transmission amplitudes gamma_s, gamma_p, tau_s, tau_p and the energies
R_s, R_p, T_s, T_p with mpmath at 50 significant digits.

Method (written independently of the crate's gamma/tau recurrence)
------------------------------------------------------------------
The characteristic (transfer) matrix method on continuous tangential field pairs (U, V).
In a medium of index N = n + ik with Snell invariant s = n0 sin(theta0) the normal wave number is
q = sqrt(N^2 - s^2) on the branch Im q >= 0 (Re q >= 0 when Im q = 0), evaluated as
sqrt((N - n0)(N + n0) + q0^2) with q0 = n0 cos(theta0) (no cancellation for media matched to the
ambient index near grazing incidence), and the
"admittance" is Y = q (s polarization, U = E_y) or Y = q / N^2 (p polarization, U = H_y).
With forward/backward amplitudes A, B: U = A + B, V = Y (A - B), and both U and V are
continuous at every boundary. Across a layer of thickness d (beta = 2 pi q d / lambda) the pair
at the top is obtained from the pair at the bottom by
    [[cos beta, -i sin(beta)/Y], [-i Y sin(beta), cos beta]],
with sin(beta)/Y evaluated as (2 pi d / lambda) * sinc(beta) * (1 or N^2), regular at q = 0.
Starting from the substrate (a single forward wave: U = 1, V = Y_sub) up to the ambient
boundary gives (u, v); then with D = Y0 u + v:
    r = (Y0 u - v) / D,   t = 2 Y0 / D  (amplitude of the substrate wave per incident amplitude,
                                          in the polarization's field U).
For s these are gamma_s and tau_s (electric field ratios). For p, U is the magnetic field, so
gamma_p = r (Born & Wolf sign: gamma_p = -gamma_s at normal incidence) and the electric-field
transmission is tau_p = t * n0 / N_sub. Energies follow /work/shared/DESIGN.md:
    R = |gamma|^2,  T_s = Re(q_sub)/q0 |tau_s|^2,  T_p = Re(q_sub conj(N_sub)/N_sub)/q0 |tau_p|^2,
and T = 0 at exactly grazing incidence (q0 = 0, the limit of the formulas). T is the flux into
the substrate even if the substrate absorbs.

Precision and self-checks
-------------------------
Every case is computed at 50 and again at 80 significant digits; the script stops if any
recorded quantity differs by more than 1e-35 between the two. For lossless stacks it checks
R + T = 1 to 1e-35 (with T = 0 beyond a critical angle of the substrate), and for bare
boundaries it checks gamma and tau against DESIGN.md's Fresnel formulas to 1e-40. mpmath has an
unbounded exponent range, so opaque layers and frustrated-TIR gaps neither overflow nor
underflow; the growing mode of the matrix is the physical one, so no cancellation hurts R or T.

Input rounding
--------------
Inputs are f64 values (written to JSON with Python's shortest round-trip repr) and are used
exactly. Near a critical angle of the substrate (N_sub ~ s) the exact answer is infinitely
sensitive to the inputs (q_sub has a branch point), and an f64 implementation that rounds
s = n0 sin(theta0), cos(theta0) or the substrate index cannot do better than that sensitivity
allows. So each case also records "input_spread": the largest change of any recorded quantity
when s is moved by a relative 2^-51 (about 4 ulp) either way, with q0 = n0 cos(theta0) kept, or
when the substrate index is scaled by 1 +- 2^-51. It is ~1e-16 except near a substrate critical
angle (category "substrate_critical") and for vanishing layers between index-matched media near
grazing incidence ("matched_vanishing"). A bare boundary or a real film between exactly
index-matched media ("matched_substrate") is computable exactly (q_sub = q0), although its spread
is large: there the exact equality of the inputs matters, and a test should grant no spread. "Singular layer" cases choose the layer index as
fl(n0 * sqrt((1 - c)(1 + c))), the f64 value of s by DESIGN.md's formula, so that an f64
implementation sees q_j = 0 or within rounding of it (the result is smooth in q_j^2 there, so
this choice does not make the reference ill-conditioned).

How to run
----------
    python3 tools/reference/mpmath_reference.py            # writes tests/data/reference.json
    python3 tools/reference/mpmath_reference.py OUT.json   # elsewhere
Needs python3 with mpmath (tested with 1.3.0). Deterministic: random stacks come from
random.Random with fixed seeds; the output is byte-identical between runs. Prints the run time.
"""

import json
import math
import os
import random
import sys
import time

import mpmath
from mpmath import mp, mpc, mpf

DIGITS = 50
CHECK_DIGITS = 80
OUT_DIGITS = 25

METALS = [
    (0.05, 3.3),
    (1.0, 6.9),
    (0.05, 4.2),
    (0.13, 3.0),
    (1.2, 7.0),
    (0.27, 2.9),
    (2.5, 3.0),
    (3.9, 0.02),
]


def branch_sqrt(z):
    """sqrt(z) with Im >= 0, and Re >= 0 when Im = 0."""
    w = mpmath.sqrt(z)
    if w.imag < 0 or (w.imag == 0 and w.real < 0):
        w = -w
    return w


def normal_wavenumber(index, n0, q0, ds2):
    """q = sqrt(N^2 - s^2) written as sqrt((N - n0)(N + n0) + q0^2 - ds2).

    With s^2 = n0^2 - q0^2 + ds2 (ds2 = 0 for the case itself, a tiny shift for the input-rounding
    spread). This form has no cancellation for a medium index-matched to the ambient one.
    """
    return branch_sqrt((index - n0) * (index + n0) + q0 * q0 - ds2)


def sinc(z):
    if z == 0:
        return mpc(1)
    return mpmath.sin(z) / z


def solve(n0, layers, substrate, q0, ds2, wavelength_nm):
    """Amplitudes and energies for both polarizations at q0 = n0 cos(theta0), with the Snell
    invariant s^2 = n0^2 - q0^2 + ds2 (mp numbers)."""
    n0 = mpf(n0)
    k0 = 2 * mp.pi / mpf(wavelength_nm)
    n_sub = mpc(substrate[0], substrate[1])
    q_sub = normal_wavenumber(n_sub, n0, q0, ds2)
    out = {}
    for pol in ("s", "p"):
        if pol == "s":
            y_sub = q_sub
            y0 = q0
        else:
            y_sub = q_sub / (n_sub * n_sub)
            y0 = q0 / (n0 * n0)
        u, v = mpc(1), y_sub
        for n, k, d in reversed(layers):
            index = mpc(n, k)
            q = normal_wavenumber(index, n0, q0, ds2)
            k0d = k0 * mpf(d)
            beta = q * k0d
            c, sn = mpmath.cos(beta), mpmath.sin(beta)
            # sin(beta)/q and q sin(beta), regular at q = 0.
            sin_over_q = k0d * sinc(beta)
            q_sin = q * sn
            if pol == "s":
                sin_over_y, y_sin = sin_over_q, q_sin
            else:
                n2 = index * index
                sin_over_y, y_sin = n2 * sin_over_q, q_sin / n2
            u, v = c * u - 1j * sin_over_y * v, -1j * y_sin * u + c * v
        den = y0 * u + v
        r = (y0 * u - v) / den
        t = 2 * y0 / den
        if pol == "p":
            t = t * n0 / n_sub
        if q0 > 0:
            if pol == "s":
                factor = q_sub.real / q0
            else:
                factor = (q_sub * mpmath.conj(n_sub) / n_sub).real / q0
            big_t = factor * abs(t) ** 2
        else:
            big_t = mpf(0)
        out["gamma_" + pol] = r
        out["tau_" + pol] = t
        out["R" + pol] = abs(r) ** 2
        out["T" + pol] = big_t
    return out


KEYS = ["Rs", "Rp", "Ts", "Tp"]
AMP_KEYS = ["gamma_s", "gamma_p", "tau_s", "tau_p"]


def flat(res):
    vals = [res[k] for k in KEYS]
    for k in AMP_KEYS:
        vals += [res[k].real, res[k].imag]
    return vals


def invariants(n0, cos_theta):
    """s^2 and q0 for a cos_theta (exact f64 value)."""
    c = mpf(cos_theta)
    n0 = mpf(n0)
    return n0 * n0 * (1 - c) * (1 + c), n0 * c


def evaluate_case(case):
    n0, layers, sub = case["ambient"], case["layers"], case["substrate"]
    lam, ct = case["wavelength_nm"], case["cos_theta"]
    with mp.workdps(CHECK_DIGITS):
        _, q0 = invariants(n0, ct)
        hi = flat(solve(n0, layers, sub, q0, 0, lam))
    with mp.workdps(DIGITS):
        s2, q0 = invariants(n0, ct)
        res = solve(n0, layers, sub, q0, 0, lam)
        base = flat(res)
        for a, b in zip(base, hi):
            if abs(a - b) > mpf("1e-35"):
                raise SystemExit(f"precision self-check failed for case {case['id']}: {a} vs {b}")
        lossless = all(k == 0 for _, k, _ in layers) and sub[1] == 0
        if lossless:
            for pol in ("s", "p"):
                total = res["R" + pol] + res["T" + pol]
                if abs(total - 1) > mpf("1e-35"):
                    raise SystemExit(f"energy self-check failed for case {case['id']} ({pol}): R+T = {total}")
        if not layers:
            # A bare boundary must reproduce DESIGN.md's Fresnel coefficients (Born & Wolf p).
            n_a, n_b = mpf(n0), mpc(sub[0], sub[1])
            qa = q0
            qb = normal_wavenumber(n_b, n_a, q0, 0)
            dp = n_b * n_b * qa + n_a * n_a * qb
            fresnel = {
                "gamma_s": (qa - qb) / (qa + qb) if qa + qb != 0 else None,
                "tau_s": 2 * qa / (qa + qb) if qa + qb != 0 else None,
                "gamma_p": (n_b * n_b * qa - n_a * n_a * qb) / dp if dp != 0 else None,
                "tau_p": 2 * n_a * n_b * qa / dp if dp != 0 else None,
            }
            for key, want in fresnel.items():
                if want is not None and abs(res[key] - want) > mpf("1e-40"):
                    raise SystemExit(f"Fresnel self-check failed for case {case['id']} ({key}): {res[key]} vs {want}")
        spread = mpf(0)
        for sign in (-1, 1):
            # s -> s (1 + delta): s^2 grows by s^2 ((1 + delta)^2 - 1).
            delta = sign * mpf(2) ** -51
            other = flat(solve(n0, layers, sub, q0, s2 * ((1 + delta) ** 2 - 1), lam))
            spread = max(spread, max(abs(a - b) for a, b in zip(base, other)))
            # The substrate index N_sub -> N_sub (1 + delta).
            moved = [mpf(sub[0]) * (1 + delta), mpf(sub[1]) * (1 + delta)]
            other = flat(solve(n0, layers, moved, q0, 0, lam))
            spread = max(spread, max(abs(a - b) for a, b in zip(base, other)))
    rec = dict(case)
    fmt = lambda x: mpmath.nstr(x, OUT_DIGITS, strip_zeros=False)
    for key in KEYS:
        rec[key] = fmt(res[key])
    for key in AMP_KEYS:
        rec[key + "_re"] = fmt(res[key].real)
        rec[key + "_im"] = fmt(res[key].imag)
    rec["input_spread"] = mpmath.nstr(spread, 3)
    return rec


def f64_snell(n0, c):
    """s as an f64 implementation of DESIGN.md computes it: n0 * sqrt((1 - c)(1 + c))."""
    return n0 * math.sqrt((1.0 - c) * (1.0 + c))


# ----------------------------------------------------------------------------- case generators


def random_dielectric(rng):
    n = rng.choice([1.38, 1.46, 1.52, 2.3, 1.0, 1.33]) if rng.random() < 0.4 else rng.uniform(1.0, 3.5)
    k = 0.0
    r = rng.random()
    if r < 0.15:
        k = rng.uniform(0.0, 0.1)
    elif r < 0.25:
        k = 10 ** rng.uniform(-8, -2)
    return [n, k]


def random_metal(rng):
    if rng.random() < 0.6:
        return list(rng.choice(METALS))
    return [rng.uniform(0.02, 3.0), rng.uniform(0.5, 9.0)]


def random_thickness(rng, metal):
    r = rng.random()
    if r < 0.05:
        return 0.0
    if metal:
        if r < 0.85:
            return 10 ** rng.uniform(-1, 1.7)
        return rng.uniform(0.0, 2000.0)
    if r < 0.35:
        return 10 ** rng.uniform(-1, 2.5)
    return rng.uniform(0.0, 2000.0)


def random_cos(rng):
    r = rng.random()
    if r < 0.05:
        return 0.0
    if r < 0.08:
        return 1.0
    if r < 0.18:
        return 10 ** rng.uniform(-9, -2)
    return rng.random()


def random_stack(rng, max_layers=20):
    n0 = rng.choice([1.0, 1.0, 1.0, 1.33, 1.5, rng.uniform(1.0, 2.0)])
    layers = []
    for _ in range(rng.randint(0, max_layers)):
        metal = rng.random() < 0.25
        nk = random_metal(rng) if metal else random_dielectric(rng)
        layers.append([nk[0], nk[1], random_thickness(rng, metal)])
    sub = random_metal(rng) if rng.random() < 0.4 else random_dielectric(rng)
    return n0, layers, sub


def cases():
    out = []

    def add(category, n0, layers, sub, cos_theta, wavelength_nm):
        out.append(
            {
                "id": len(out),
                "category": category,
                "ambient": float(n0),
                "layers": [[float(n), float(k), float(d)] for n, k, d in layers],
                "substrate": [float(sub[0]), float(sub[1])],
                "cos_theta": float(cos_theta),
                "wavelength_nm": float(wavelength_nm),
            }
        )

    # Random stacks: 0-20 layers, dielectrics and metals, all angles.
    rng = random.Random(20001)
    for _ in range(160):
        n0, layers, sub = random_stack(rng)
        add("random", n0, layers, sub, random_cos(rng), rng.uniform(380.0, 780.0))

    # Grazing incidence: exactly 0 and near it.
    rng = random.Random(20002)
    for c in [0.0, 0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 1e-2]:
        for _ in range(3):
            n0, layers, sub = random_stack(rng, 8)
            add("grazing", n0, layers, sub, c, rng.uniform(380.0, 780.0))

    # Wavelength extremes.
    rng = random.Random(20003)
    for lam in [200.0, 2000.0]:
        for _ in range(10):
            n0, layers, sub = random_stack(rng, 12)
            add("wavelength_extremes", n0, layers, sub, random_cos(rng), lam)

    # The singular layer: real layer index = s (as f64), and within 1e-12..1e-4 of it.
    rng = random.Random(20004)
    offsets = [0.0, 1e-12, -1e-12, 1e-10, -1e-10, 1e-8, -1e-8, 1e-6, -1e-6, 1e-4, -1e-4]
    geometries = [(1.0, 0.6), (1.5, 0.3919), (1.0, 0.05), (2.0, 0.8), (1.33, 0.2)]
    for i, off in enumerate(offsets):
        for n0, c in geometries:
            s = f64_snell(n0, c)
            n_sing = s + off
            d = [5.0, 120.0, 1000.0, 5000.0][(i + int(c * 10)) % 4]
            lam = rng.uniform(400.0, 700.0)
            above = [[rng.uniform(1.3, 2.4), 0.0, rng.uniform(10, 500)]]
            below = [[rng.uniform(1.3, 2.4), 0.0, rng.uniform(10, 500)]]
            metal = list(rng.choice(METALS)) + [rng.uniform(1, 30)]
            # Neighbours on both sides, dielectric substrate.
            add("singular_layer", n0, above + [[n_sing, 0.0, d]] + below, [1.52, 0.0], c, lam)
            # Last layer above the substrate, metal above it, metal substrate.
            add("singular_layer", n0, [metal, [n_sing, 0.0, d]], list(rng.choice(METALS)), c, lam)
        # A run of two singular layers (thin and thick) between dielectrics.
        n0, c = geometries[i % len(geometries)]
        s = f64_snell(n0, c)
        add(
            "singular_layer",
            n0,
            [[1.9, 0.0, 80.0], [s + off, 0.0, 3.0], [s - off, 0.0, 2500.0], [1.45, 0.0, 200.0]],
            [1.6, 0.0],
            c,
            550.0,
        )
        # Single singular layer alone on a substrate, and with a tiny k.
        add("singular_layer", n0, [[s + off, 0.0, 700.0]], [2.0, 0.0], c, 500.0)
        add("singular_layer", n0, [[s + off, 1e-7, 700.0]], [0.05, 3.3], c, 500.0)
    # Singular layers where Im(beta) is large (opaque evanescent layer) and near the crate's
    # switching threshold |q| = 0.1 |N|.
    for n0, c in geometries:
        s = f64_snell(n0, c)
        add("singular_layer", n0, [[1.7, 0.0, 90.0], [s - 1e-3, 0.0, 40000.0], [1.7, 0.0, 90.0]], [1.5, 0.0], c, 500.0)
        for fac in [0.0999, 0.1, 0.1001]:
            # N with |q| = fac * N: N^2 - s^2 = fac^2 N^2  ->  N = s / sqrt(1 - fac^2)
            n_thr = s / math.sqrt(1.0 - fac * fac)
            add("singular_layer", n0, [[2.1, 0.0, 60.0], [n_thr, 0.0, 800.0], [1.4, 0.0, 150.0]], [1.52, 0.0], c, 550.0)
            add("singular_layer", n0, [[2.1, 0.0, 60.0], [s * 0.995, 0.0, 3000.0]], [1.52, 0.0], c, 550.0)

    # The substrate itself at (and near) its critical angle.
    for off in offsets:
        for n0, c in geometries:
            if f64_snell(n0, c) + off <= 0:
                continue
            s = f64_snell(n0, c)
            add("substrate_critical", n0, [], [s + off, 0.0], c, 600.0)
            add("substrate_critical", n0, [[1.8, 0.0, 150.0], [0.05, 3.3, 4.0]], [s + off, 0.0], c, 600.0)
            # Singular last layer on a substrate at its critical angle (same index: q = 0 on both sides).
            add("substrate_critical", n0, [[1.8, 0.0, 150.0], [s + off, 0.0, 300.0]], [s + off, 0.0], c, 600.0)

    # A substrate index-matched to the ambient medium near grazing incidence (the substrate is then
    # at its critical angle too): a free-standing film (air | water | air), a bare matched boundary,
    # and a thin coat between matched media.
    for c in [1e-9, 1e-7, 1e-5, 1e-3, 0.05]:
        add("matched_substrate", 1.0, [[1.33, 0.0, 500.0]], [1.0, 0.0], c, 550.0)
        add("matched_substrate", 1.0, [[1.33, 0.0, 10.0]], [1.0, 0.0], c, 550.0)
        add("matched_substrate", 1.5, [], [1.5, 0.0], c, 550.0)
        add("matched_substrate", 1.5, [[1.38, 0.0, 100.0]], [1.5, 0.0], c, 550.0)
        add("matched_substrate", 1.5, [[0.05, 3.3, 5.0]], [1.5, 0.0], c, 550.0)
        # Vanishing layers between matched media: a zero-thickness metal layer, a 0.01 nm one.
        add("matched_vanishing", 1.0, [[0.13, 3.0, 0.0]], [1.0, 0.0], c, 530.0)
        add("matched_vanishing", 1.0, [[0.13, 3.0, 0.01]], [1.0, 0.0], c, 530.0)
        add("matched_vanishing", 1.5, [[2.3, 0.0, 0.0], [1.38, 0.0, 0.01]], [1.5, 0.0], c, 530.0)
        add("matched_vanishing", 1.5, [[1.38, 0.0, 0.01], [0.05, 3.3, 0.0], [1.38, 0.0, 0.01]], [1.5, 0.0], c, 530.0)

    # Frustrated total internal reflection across a gap of n = 1.0 between n = 1.5 media.
    for gap in [100e3, 10e3, 1000.0, 300.0, 100.0, 10.0]:
        for c in [0.0, 0.2, 0.5, 0.7, 0.74, 0.75, 0.9, 1.0]:
            add("frustrated_tir", 1.5, [[1.0, 0.0, gap]], [1.5, 0.0], c, 550.0)

    # A 10 um layer of 0.05 + 4.2i.
    for c in [1.0, 0.7, 0.2, 1e-6]:
        for sub in [[1.52, 0.0], [0.05, 4.2], [1.0, 6.9]]:
            add("thick_metal", 1.0, [[1.4, 0.0, 300.0], [0.05, 4.2, 10000.0]], sub, c, 550.0)
            add("thick_metal", 1.0, [[0.05, 4.2, 10000.0]], sub, c, 400.0)

    # Extreme extinction coefficients.
    rng = random.Random(20005)
    for k in [1e-12, 20.0]:
        for _ in range(8):
            n0, layers, sub = random_stack(rng, 6)
            layers.insert(rng.randint(0, len(layers)), [rng.uniform(0.1, 2.5), k, rng.uniform(0.01, 1500.0)])
            add("extreme_k", n0, layers, sub, random_cos(rng), rng.uniform(380, 780))
        add("extreme_k", 1.0, [], [1.5, k], 0.8, 500.0)
        add("extreme_k", 1.0, [[1.5, k, 1000.0]], [1.5, 0.0], 0.8, 500.0)

    # Ultra-thin (0.01 nm) layers.
    rng = random.Random(20006)
    for _ in range(12):
        n0, layers, sub = random_stack(rng, 6)
        thin = []
        for _ in range(rng.randint(1, 20)):
            nk = random_metal(rng) if rng.random() < 0.3 else random_dielectric(rng)
            thin.append([nk[0], nk[1], 0.01])
        pos = rng.randint(0, len(layers))
        add("ultrathin", n0, layers[:pos] + thin + layers[pos:], sub, random_cos(rng), rng.uniform(380, 780))

    # Quarter-wave Bragg mirrors of 2.3 / 1.38 on 1.52 designed for 550 nm.
    for count in [50, 1000]:
        layers = []
        for j in range(count):
            n = 2.3 if j % 2 == 0 else 1.38
            layers.append([n, 0.0, 550.0 / (4.0 * n)])
        for lam, c in [(550.0, 1.0), (550.0, 0.6), (620.0, 1.0), (480.0, 0.9), (700.0, 1.0)]:
            if count == 1000 and (lam, c) in [(480.0, 0.9)]:
                continue
            add("bragg", 1.0, layers, [1.52, 0.0], c, lam)

    # Incidence from the substrate side of stacks with a transparent substrate: the case is the
    # reversed stack; "reverse_of" records the stack as written from the ambient side.
    rng = random.Random(20007)
    added = 0
    while added < 24:
        n0, layers, sub = random_stack(rng, 12)
        if sub[1] != 0.0:
            continue
        c = random_cos(rng)
        lam = rng.uniform(380.0, 780.0)
        add("from_substrate", sub[0], list(reversed(layers)), [n0, 0.0], c, lam)
        out[-1]["reverse_of"] = {
            "ambient": float(n0),
            "layers": [[float(n), float(k), float(d)] for n, k, d in layers],
            "substrate": [float(sub[0]), float(sub[1])],
        }
        added += 1

    # Total internal reflection at a bare or coated boundary from a dense ambient medium.
    for c in [0.0, 0.3, 0.6, 0.7454, 0.9]:
        add("tir", 1.5, [], [1.0, 0.0], c, 550.0)
        add("tir", 1.5, [[1.2, 0.0, 400.0], [2.0, 0.0, 90.0]], [1.0, 0.0], c, 550.0)
    return out


def main():
    start = time.time()
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "tests", "data", "reference.json")
    records = [evaluate_case(c) for c in cases()]
    doc = {
        "description": "High-precision reference values (mpmath, 50 digits, characteristic matrix) "
        "for multifilm; generated by tools/reference/mpmath_reference.py. Inputs are f64 values; "
        "layers are [n, k, thickness_nm]; substrate is [n, k].",
        "digits": DIGITS,
        "cases": records,
    }
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(doc, f, separators=(",", ":"))
        f.write("\n")
    counts = {}
    for r in records:
        counts[r["category"]] = counts.get(r["category"], 0) + 1
    print(f"wrote {len(records)} cases to {path}: {counts}")
    print(f"run time {time.time() - start:.1f} s")


if __name__ == "__main__":
    main()
