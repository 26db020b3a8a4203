"""Differential kinematics (the chapter's section 3.3): joint rates for a TCP twist, damped
near singularities, and one step of resolved motion rate control."""

from __future__ import annotations

import numpy as np

__all__ = ["damped_solve", "rate_limited"]


def damped_solve(J: np.ndarray, v: np.ndarray, damping: float, threshold: float) -> np.ndarray:
    """J^+ v with singular-value-dependent damping (Nakamura/Maciejewski).

    lambda^2 = damping^2 (1 - (sigma_min / threshold)^2) when sigma_min < threshold, else 0:
    exact inverse (square J) or minimum-norm pseudo-inverse (wide J) away from singularities,
    so that the rates stay bounded by ``|v| / (2 damping)`` at a singularity.
    """
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    sigma_min = s[-1] if len(s) == min(m, n) and m <= n else 0.0
    lam2 = 0.0
    if sigma_min < threshold:
        lam2 = damping**2 * (1.0 - (sigma_min / threshold) ** 2)
    inv = s / (s**2 + lam2) if lam2 > 0 else np.where(s > 1e-12, 1.0 / np.maximum(s, 1e-300), 0.0)
    return Vt.T @ (inv * (U.T @ v))


def rate_limited(
    q: np.ndarray, qdot: np.ndarray, lower: np.ndarray, upper: np.ndarray, velocity: np.ndarray
) -> np.ndarray:
    """`qdot` scaled down, all joints together, to respect the velocity limits, with the
    joints that sit at a position limit moving only away from it (so that jogging out of a
    limit always works)."""
    scale = np.max(np.abs(qdot) / velocity)
    if scale > 1.0:
        qdot = qdot / scale
    at_low = (q <= lower + 1e-12) & (qdot < 0)
    at_high = (q >= upper - 1e-12) & (qdot > 0)
    return np.where(at_low | at_high, 0.0, qdot)
