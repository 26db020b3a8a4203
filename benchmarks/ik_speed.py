"""IK speed on UR5: pendant's Robot.ik beside Robotics Toolbox for Python's C++ ik_LM, on the
same URDF, the same 1000 targets and the same seeds, in one run.

    pip install -e ".[bench]"
    python benchmarks/ik_speed.py [-n 1000] [--robot ur5]

Targets are FK of random joint values within limits (numpy default_rng(0)). Success means
FK(q) within 1e-6 m and 1e-6 rad of the target and q within the joint limits, checked with
Pinocchio independently of either solver. Bars (issue #2): nearby seed <= 30 us median;
random seeds >= 99.9 % success with median <= 150 us.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peer_rtb  # noqa: E402

from pendant import Robot, UnreachableError  # noqa: E402


def time_pendant(robot, targets, seeds, warmup=20):
    for k in range(min(warmup, len(targets))):
        try:
            robot.ik(targets[k], seeds[k])
        except UnreachableError:
            pass
    times, qs = [], []
    for T, seed in zip(targets, seeds, strict=True):
        t0 = time.perf_counter()
        try:
            q = robot.ik(T, seed)
        except UnreachableError:
            q = np.full(robot.dof, np.nan)
        times.append(time.perf_counter() - t0)
        qs.append(q)
    return np.array(times), np.array(qs)


def row(name, times, ok):
    return (
        f"{name:<34}{np.median(times) * 1e6:>10.1f}{np.percentile(times, 95) * 1e6:>10.1f}"
        f"{100 * ok.mean():>11.2f}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("-n", type=int, default=1000)
    ap.add_argument("--robot", default="ur5")
    ap.add_argument("--no-peer", action="store_true", help="skip Robotics Toolbox")
    args = ap.parse_args(argv)

    robot = Robot.load(args.robot)
    urdf = robot.urdf_path
    fk = peer_rtb.PinFk(urdf, robot.tcp_frame)
    rng = np.random.default_rng(0)
    q_true, targets = peer_rtb.make_targets(fk, args.n, rng)
    near = peer_rtb.nearby_seeds(fk, q_true, rng, 0.05)
    rand = peer_rtb.random_q(fk, args.n, rng)

    print(
        f"robot {robot.name} ({robot.urdf_path.name}), IK: "
        f"{robot.closed_form_family or 'numerical'}; {args.n} targets"
    )
    print(f"{'solver / seeds':<34}{'median us':>10}{'p95 us':>10}{'success %':>11}")
    for label, seeds in (("nearby seed (+-0.05 rad)", near), ("random seed", rand)):
        t, q = time_pendant(robot, targets, seeds)
        ok = peer_rtb.verify(fk, targets, np.nan_to_num(q, nan=1e9))["success"]
        print(row(f"pendant  {label}", t, ok))
        if args.no_peer:
            continue
        try:
            chain = peer_rtb.load_rtb(urdf, robot.tcp_frame)
        except RuntimeError as exc:
            print(f"  (Robotics Toolbox unavailable: {exc})")
            continue
        slimit = 1 if seeds is near else 100
        out = peer_rtb.solve_batch(chain, targets, seeds, slimit=slimit)
        ok = peer_rtb.verify(fk, targets, out["q"])["success"]
        print(row(f"rtb ik_LM {label}", out["times_s"], ok))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
