"""The joints of a robot as a value: names, kinds and limits, with the joint-space
arithmetic every solver needs (clamping, whole turns, wrapping)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Joints"]

_TWO_PI = 2.0 * math.pi


def _readonly(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Joints:
    """The n moving joints of a robot, in the order of every joint vector. Arrays are
    read-only."""

    names: tuple[str, ...]
    """URDF joint names."""
    kinds: tuple[str, ...]
    """'revolute' or 'prismatic' per joint."""
    lower: np.ndarray
    """(n,) lower position limits [rad or m]."""
    upper: np.ndarray
    """(n,) upper position limits [rad or m]."""
    velocity: np.ndarray
    """(n,) velocity limits [rad/s or m/s]."""
    acceleration: np.ndarray
    """(n,) acceleration limits [rad/s^2 or m/s^2]."""
    home: np.ndarray
    """(n,) home configuration [rad or m]."""

    revolute: np.ndarray = field(init=False, repr=False)
    """(n,) bool: True for revolute joints (values in rad), False for prismatic (m)."""
    lower_exact: list[float] = field(init=False, repr=False)
    """The lower limits as floats (the closed-form fast paths)."""
    upper_exact: list[float] = field(init=False, repr=False)
    """The upper limits as floats."""
    seed_weights: list[float] = field(init=False, repr=False)
    """1 / velocity limit per joint: distances to a seed are time-like."""

    def __post_init__(self):
        for name in ("lower", "upper", "velocity", "acceleration", "home"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))
        revolute = np.array([k == "revolute" for k in self.kinds])
        revolute.setflags(write=False)
        object.__setattr__(self, "revolute", revolute)
        # the limits as plain floats, for the closed-form fast paths
        object.__setattr__(self, "lower_exact", self.lower.tolist())
        object.__setattr__(self, "upper_exact", self.upper.tolist())
        object.__setattr__(self, "seed_weights", (1.0 / self.velocity).tolist())

    @property
    def dof(self) -> int:
        return len(self.names)

    def clip(self, q) -> np.ndarray:
        """`q` clamped into the position limits."""
        return np.clip(np.asarray(q, dtype=float), self.lower, self.upper)

    def outside(self, q: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
        """Indices of the joints of `q` outside their limits (by more than `tolerance`)."""
        return np.flatnonzero((q < self.lower - tolerance) | (q > self.upper + tolerance))

    def wrap(self, q: np.ndarray) -> np.ndarray:
        """Revolute joints wrapped into [-pi, pi), prismatic ones as they are."""
        return np.where(self.revolute, (q + math.pi) % _TWO_PI - math.pi, q)

    def nearest_equivalent(self, q, seed) -> np.ndarray | None:
        """`q` with each revolute joint shifted by a multiple of 2 pi to be nearest the seed
        while within limits; None when some joint cannot be brought within limits."""
        out = np.array(q, dtype=float)
        for i in range(len(out)):
            lo, hi = self.lower[i], self.upper[i]
            if not self.revolute[i]:
                if not (lo - 1e-9 <= out[i] <= hi + 1e-9):
                    return None
                continue
            k_lo = math.ceil((lo - 1e-9 - out[i]) / _TWO_PI)
            k_hi = math.floor((hi + 1e-9 - out[i]) / _TWO_PI)
            if k_lo > k_hi:
                return None
            k = round((seed[i] - out[i]) / _TWO_PI)
            k = min(max(k, k_lo), k_hi)
            out[i] = min(max(out[i] + _TWO_PI * k, lo), hi)
        return out

    def random(self, rng: np.random.Generator) -> np.ndarray:
        """A random configuration within the limits (and within +-2 pi)."""
        lo = np.maximum(self.lower, -_TWO_PI)
        hi = np.minimum(self.upper, _TWO_PI)
        return rng.uniform(lo, hi)
