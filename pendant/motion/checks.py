"""Checks along a sampled motion: each problem becomes a :class:`~pendant.findings.Finding`
with the time of the sample where it is worst."""

from __future__ import annotations

import math

import numpy as np

from ..findings import Finding
from ..units import format_joint_value, joint_scale, joint_unit

__all__ = [
    "sample_kinematics",
    "sigma_min_of",
    "sigma_min_screened",
    "sigma_min_screened_with_mask",
    "singularity_findings",
    "singularity_finding",
    "true_runs",
    "limit_rate_findings",
    "jump_findings",
    "joint_limit_finding",
    "worst_velocity",
    "worst_acceleration",
    "joint_velocity_finding",
    "joint_acceleration_finding",
    "first_jump",
    "configuration_change_finding",
]


def sigma_min_of(J: np.ndarray) -> np.ndarray:
    """(N,) smallest singular value of each of (N, m, n) task Jacobians (zero when n < m).

    From the smallest eigenvalue of J J^T (twice as fast as a batched SVD here); resolves
    sigma_min down to ~1e-8 of sigma_max, far below any singularity threshold.
    """
    if J.shape[2] < J.shape[1]:
        return np.zeros(len(J))
    # the transpose contiguous: twice as fast a product, the same numbers
    lam = np.linalg.eigvalsh(J @ np.ascontiguousarray(J.transpose(0, 2, 1)))[:, 0]
    return np.sqrt(np.maximum(lam, 0.0))


SCREEN_STRIDE = 16
"""Of :func:`sigma_min_screened`: one sample in this many has its sigma_min computed, the
reference for its neighbours' bounds."""


def sigma_min_screened(J: np.ndarray, threshold: float) -> np.ndarray:
    """:func:`sigma_min_of` where it is under `threshold` (or 1e-9, the exactly singular),
    elsewhere a value above both: for what only the stretches under the threshold, their
    minima and the exactly singular samples are taken from (a check's summary).

    Each sample's sigma_min is bounded from below by a nearby reference sample's (one in
    :data:`SCREEN_STRIDE`, computed): by Weyl's inequality sigma_min(A) >= sigma_min(B) -
    ||A - B||_2 >= sigma_min(B) - ||A - B||_F. Where that bound, less a margin far above the
    rounding of either, is over the threshold, the value is not computed (nor needed: the
    sample is in no stretch and not singular); elsewhere it is, as :func:`sigma_min_of` does
    for each matrix on its own (the same numbers).
    """
    return sigma_min_screened_with_mask(J, threshold)[0]


def sigma_min_screened_with_mask(J: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """(sigma, exact): :func:`sigma_min_screened`'s values and which of them are
    :func:`sigma_min_of`'s (the others are bounds over the threshold)."""
    n = len(J)
    if J.shape[2] < J.shape[1] or n <= SCREEN_STRIDE:
        return sigma_min_of(J), np.ones(n, dtype=bool)
    level = max(float(threshold), 1e-9)
    S = SCREEN_STRIDE
    ref = np.arange(0, n, S)
    if ref[-1] != n - 1:
        ref = np.append(ref, n - 1)
    s_ref = sigma_min_of(J[ref])
    flat = J.reshape(n, -1)
    # the reference before each sample and the one after it
    before = np.arange(n) // S
    after = np.minimum(before + 1, len(ref) - 1)
    d_before = flat - flat[ref[before]]
    d_after = flat - flat[ref[after]]
    scale = float(np.abs(flat[ref]).max())
    # over the rounding of eigvalsh's sigma_min (~1e-8 sigma_max near zero) and the norms
    margin = 1e-6 * (1.0 + scale) ** 2
    sigma = np.maximum(
        s_ref[before] - np.sqrt(np.einsum("ij,ij->i", d_before, d_before)),
        s_ref[after] - np.sqrt(np.einsum("ij,ij->i", d_after, d_after)),
    )
    sigma -= margin  # over the level where it is not computed
    sigma[ref] = s_ref
    todo = sigma <= level
    todo[ref] = False
    if todo.any():
        sigma[todo] = sigma_min_of(J[todo])
    todo[ref] = True
    return sigma, todo


def sample_kinematics(robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 4, 4) TCP poses and (N,) sigma_min at (N, n) joint values."""
    tcp, J = robot.sample(q)
    return tcp, sigma_min_of(J)


def true_runs(mask: np.ndarray):
    """(start, stop) index pairs of the runs of True in a boolean array."""
    if not mask.any():
        return []
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def singularity_findings(robot, t, q, sigma, opt, *, severity="warning", what="motion"):
    """One finding per stretch of samples with sigma_min under the threshold."""
    out = []
    for a, b in true_runs(sigma < opt.singularity_threshold):
        k = a + int(np.argmin(sigma[a:b]))
        out.append(
            singularity_finding(
                robot, q[k], float(t[k]), float(t[a]), float(t[b - 1]), opt, severity, what
            )
        )
    return out


def singularity_finding(robot, q_worst, time, start, end, opt, severity="warning", what="motion"):
    """'singularity': the stretch from `start` to `end` [s] is under the threshold, worst at
    `q_worst` (at `time`)."""
    s = robot.singularity(q_worst)
    named = s.kind in ("wrist", "elbow", "shoulder")
    article = "an" if s.kind[:1] in ("a", "e", "i", "o", "u") else "a"
    kind = (
        f"{article} {s.kind} singularity"
        if named
        else f"a singularity (the TCP cannot move {s.kind})"
    )
    return Finding(
        "singularity",
        severity,
        f"{what} passes near {kind}: sigma_min {s.sigma_min:.4f} < "
        f"{opt.singularity_threshold:g} for {end - start:.3f} s",
        time=time,
        data={
            "kind": s.kind,
            "sigma_min": s.sigma_min,
            "start": start,
            "end": end,
            "lost_direction": s.lost_direction.tolist(),
        },
    )


def joint_limit_finding(robot, i: int, value: float, *, time: float | None = None) -> Finding:
    """'joint-limit': joint `i` at `value` [rad or m] is outside its position limits."""
    rev = bool(robot.revolute[i])
    scale, unit = float(joint_scale([rev])[0]), joint_unit(rev)
    lo, hi = float(robot.lower_limits[i]), float(robot.upper_limits[i])
    return Finding(
        "joint-limit",
        "error",
        f"joint {robot.joint_names[i]} = {value * scale:.2f} {unit} is outside its limits "
        f"[{lo * scale:.2f}, {hi * scale:.2f}] {unit}",
        time=time,
        data={"joint": robot.joint_names[i], "value": value, "lower": lo, "upper": hi},
    )


def _joint_text(robot, i, value, per):
    return format_joint_value(value, bool(robot.revolute[i]), per)


def limit_rate_findings(robot, t, q, qd, qdd, dt):
    """Joint velocity and acceleration limits, from the exact rates `qd` and from the
    finite differences the controller would command between samples. The factor is how much
    slower the segment must run: v/v_max for velocity, sqrt(a/a_max) for acceleration."""
    out = []
    if len(t) < 2:
        return out
    k, i, ratio, value = worst_velocity(robot, q, qd[:-1], dt)
    if ratio > 1.0 + 1e-6:
        out.append(joint_velocity_finding(robot, i, value, ratio, float(t[k])))
    k, i, ratio, value = worst_acceleration(robot, qdd)
    if ratio > 1.0 + 1e-6:
        out.append(joint_acceleration_finding(robot, i, value, ratio, float(t[k])))
    return out


def worst_velocity(robot, q, qd, dt) -> tuple[int, int, float, float]:
    """(k, i, ratio, value): the pair of samples k, k + 1 and the joint i where the joint
    velocity is largest against its limit (the first of equals), of (K + 1, n) joint values
    `q` and the (K, n) exact rates `qd` at the first of each pair, samples `dt` [s] apart."""
    fd = np.diff(q, axis=0) / dt
    vel = np.maximum(np.abs(qd), np.abs(fd))
    ratio = vel / robot.velocity_limits
    k, i = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    return int(k), int(i), float(ratio[k, i]), float(vel[k, i])


def worst_acceleration(robot, qdd) -> tuple[int, int, float, float]:
    """(k, i, ratio, value) of the largest joint acceleration against its limit (the first of
    equals) in (K, n) accelerations `qdd`."""
    acc = np.abs(qdd)
    ratio = acc / robot.acceleration_limits
    k, i = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    return int(k), int(i), float(ratio[k, i]), float(acc[k, i])


def joint_velocity_finding(robot, i: int, value: float, ratio: float, time: float) -> Finding:
    """'joint-velocity': joint `i` would need `value`, `ratio` times its limit."""
    return Finding(
        "joint-velocity",
        "error",
        f"joint {robot.joint_names[i]} would need "
        f"{_joint_text(robot, i, value, 's')}, over its limit of "
        f"{_joint_text(robot, i, robot.velocity_limits[i], 's')}: the motion must run "
        f"{ratio:.2f} times slower",
        time=time,
        data={"joint": robot.joint_names[i], "factor": ratio, "value": value},
    )


def joint_acceleration_finding(robot, i: int, value: float, ratio: float, time: float) -> Finding:
    """'joint-acceleration': joint `i` would need `value`, `ratio` times its limit (the motion
    must run sqrt(ratio) times slower)."""
    factor = float(math.sqrt(ratio))
    return Finding(
        "joint-acceleration",
        "error",
        f"joint {robot.joint_names[i]} would need "
        f"{_joint_text(robot, i, value, 's^2')}, over its limit of "
        f"{_joint_text(robot, i, robot.acceleration_limits[i], 's^2')}: "
        "the motion must run "
        f"{factor:.2f} times slower",
        time=time,
        data={"joint": robot.joint_names[i], "factor": factor, "value": value},
    )


def jump_findings(robot, t, q, opt):
    """A jump in q between neighbouring samples: the IK changed branch in mid-path."""
    if len(t) < 2:
        return []
    jump = first_jump(robot, q, opt)
    if jump is None:
        return []
    k, i, step = jump
    return [configuration_change_finding(robot, i, step, float(t[k + 1]))]


def first_jump(robot, q, opt) -> tuple[int, int, float] | None:
    """(k, i, step): the first pair of samples k, k + 1 (and its first joint i) between which
    joint i moves by more than a branch change allows, or None."""
    step = np.abs(np.diff(q, axis=0))
    allowed = np.maximum(opt.jump_threshold, 10 * robot.velocity_limits * opt.dt)
    bad = step > allowed
    if not bad.any():
        return None
    k, i = np.argwhere(bad)[0]
    return int(k), int(i), float(step[k, i])


def configuration_change_finding(robot, i: int, step: float, time: float) -> Finding:
    """'configuration-change': joint `i` jumps by `step` at `time` [s]."""
    return Finding(
        "configuration-change",
        "error",
        f"the arm changes configuration in mid-path: joint {robot.joint_names[i]} jumps by "
        f"{_joint_text(robot, i, step, 'sample')} at t={time:.3f}s",
        time=time,
        data={"joint": robot.joint_names[i], "jump": step},
    )
