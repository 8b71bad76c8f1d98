"""The largest and smallest value of x_n over a record, from its dense samples (numpy only).

Description
-----------
The record is sampled at equal steps, at least ``EXTREMA_SAMPLES`` per mesh period (those of the engineering
outputs, ``[output] engineering_samples_per_period``; the kernel's dense output: x_n and ẋ_n at every sample).  Between two consecutive samples (t₀, x₀, v₀) and (t₁, x₁, v₁), with
h = t₁ − t₀ and s = t − t₀, x_n is interpolated by the cubic Hermite polynomial

    p(s) = x₀ + v₀ s + a s² + b s³,    a = (3Δ/h − 2v₀ − v₁)/h,    b = (v₀ + v₁ − 2Δ/h)/h²,    Δ = x₁ − x₀,

which matches x and ẋ at both ends; where ẋ changes sign inside the interval, the root of p'(s) = 0
in (0, h) is a local extremum of p.  The extremes over the record are those of the samples and of
these interior extrema.  The interpolation error is of order h⁴ max|x⁽⁴⁾| / 384, and, within an
interval that holds an impact (where ẍ_n jumps), of order h² |Δẍ_n|.  Measured with 16 samples per
period: 1e-5 of the amplitude of a harmonic motion; 4e-5 of it at the impacting 1-1-0 orbit of
Fig. 13 at ω = 1.8, against the same construction on 64 samples per period; up to 1.5e-3 of the x_n
range on the Fig. 13 sweep near ω = 0.53 (several bearing-mode oscillations in one long mesh period).
"""

from __future__ import annotations

import numpy as np

EXTREMA_SAMPLES = 16  # the fewest dense samples per recorded mesh period from which the extremes of x_n are found


def hermite_extremes(x: np.ndarray, v: np.ndarray, t: np.ndarray) -> tuple[float, float]:
    """(max, min) of the cubic Hermite interpolant through samples of a coordinate and its derivative.

    Parameters
    ----------
    x, v : ndarray (m,), the coordinate and its time derivative at the samples
    t : ndarray (m,), the sample times, increasing

    Returns
    -------
    (float, float)
        NaN, NaN for no samples.
    """
    x, v, t = (np.asarray(a, dtype=float) for a in (x, v, t))
    if x.size == 0:
        return float("nan"), float("nan")
    hi, lo = float(np.max(x)), float(np.min(x))
    h = np.diff(t)
    turn = (np.sign(v[:-1]) != np.sign(v[1:])) & (h > 0)
    if not np.any(turn):
        return hi, lo
    x0, x1, v0, v1, h = x[:-1][turn], x[1:][turn], v[:-1][turn], v[1:][turn], h[turn]
    delta = (x1 - x0) / h
    a = (3.0 * delta - 2.0 * v0 - v1) / h
    b = (v0 + v1 - 2.0 * delta) / h ** 2
    # p'(s) = v0 + 2 a s + 3 b s^2 = 0 in (0, h): the root where p' changes sign (v0 and v1 differ in sign)
    disc = np.sqrt(np.maximum(a * a - 3.0 * b * v0, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        q = -(a + np.copysign(disc, a))  # the numerically stable pair of roots: q / (3b) and v0 / q
        roots = np.stack([np.where(b != 0.0, q / (3.0 * b), np.nan), np.where(q != 0.0, v0 / q, np.nan)])
        linear = np.where(a != 0.0, -v0 / (2.0 * a), np.nan)  # b = 0: p' is linear
    roots = np.where(b == 0.0, linear, roots)
    inside = (roots > 0.0) & (roots < h)
    s = np.where(inside[0], roots[0], np.where(inside[1], roots[1], np.nan))
    p = x0 + s * (v0 + s * (a + s * b))
    p = p[np.isfinite(p)]
    if p.size:
        hi, lo = max(hi, float(np.max(p))), min(lo, float(np.min(p)))
    return hi, lo


__all__ = ["EXTREMA_SAMPLES", "hermite_extremes"]
