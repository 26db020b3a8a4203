"""LIN planning speed on UR5: a 1 m straight line sampled every 1 ms (about 1000 IK points),
planned by pendant (IK at every sample, joint rates, all checks: the singularity check on
sigma_min where it can be under the threshold, the samples' own sigma_min computed when
read), beside the time of calling Robotics Toolbox's C++ ik_LM once per point of the same
path, warm-started. The plan with its sigma_min read at every sample is timed too.

    pip install -e ".[bench]"
    python benchmarks/lin_speed.py [--repeat 20]

Passes of pendant and of the peer alternate. Target (issue #15): pendant's plan_lin at most
0.33 x the peer's time for the same points, all checks included.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peer_rtb  # noqa: E402

from pendant import Robot  # noqa: E402
from pendant.motion import MotionOptions, plan_lin  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--repeat", type=int, default=50)
    ap.add_argument("--no-peer", action="store_true")
    args = ap.parse_args(argv)

    robot = Robot.load("ur5")
    line = peer_rtb.line_targets()  # (0.45, -0.5, 0.3) -> (0.45, 0.5, 0.3), tool pointing down
    T0, T1 = line[0], line[-1]
    q0 = robot.ik(T0, np.radians([-60, -90, 90, -90, -90, 0]))
    opt = MotionOptions(dt=0.001)
    # 1 m at 1 m/s with a short ramp: ~1000 samples of 1 ms
    kw = dict(speed=1.0, acceleration=100.0, options=opt)
    traj = plan_lin(robot, q0, T1, **kw)
    chain = None
    if not args.no_peer:
        try:
            chain = peer_rtb.load_rtb(robot.urdf_path, "tool0")
        except RuntimeError as exc:
            print(f"(Robotics Toolbox unavailable: {exc})")
    # pendant and the peer alternate, pass by pass, so that load hits both alike
    times, read, per, out = [], [], [], None
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        traj = plan_lin(robot, q0, T1, **kw)
        times.append(time.perf_counter() - t0)
        if chain is not None:
            out = peer_rtb.solve_batch(chain, traj.tcp, q0, warm_start=True, slimit=1, warmup=0)
            per.append(out["times_s"].sum())
        t0 = time.perf_counter()
        plan_lin(robot, q0, T1, **kw).sigma_min  # noqa: B018 - computed when read
        read.append(time.perf_counter() - t0)
    times, read = np.array(times), np.array(read)
    print(
        f"UR5 LIN 1 m, dt 1 ms: {len(traj)} samples, IK: {robot.closed_form_family}; "
        f"max deviation {traj.max_deviation * 1e3:.4f} mm; findings: "
        f"{sorted({f.code for f in traj.findings}) or 'none'}"
    )
    print(f"{'what':<48}{'median ms':>10}{'min ms':>9}")
    print(
        f"{'pendant plan_lin (IK + rates + checks)':<48}"
        f"{np.median(times) * 1e3:>10.2f}{times.min() * 1e3:>9.2f}"
    )
    print(
        f"{'  ... and its sigma_min read at every sample':<48}"
        f"{np.median(read) * 1e3:>10.2f}{read.min() * 1e3:>9.2f}"
    )
    t0 = time.perf_counter()
    for _ in range(args.repeat):
        robot.ik_path(traj.tcp, q0)
    print(f"{'pendant ik_path only':<48}{(time.perf_counter() - t0) / args.repeat * 1e3:>10.2f}")
    if out is not None:
        ok = peer_rtb.verify(peer_rtb.PinFk(robot.urdf_path, "tool0"), traj.tcp, out["q"])
        print(
            f"{'rtb ik_LM once per point (warm start)':<48}{np.median(per) * 1e3:>10.2f}"
            f"{min(per) * 1e3:>9.2f}   success {100 * ok['success'].mean():.1f} %"
        )
        print(
            f"ratio pendant / ik_LM per point (medians): {np.median(times) / np.median(per):.2f}"
            f" (min: {times.min() / min(per):.2f}); target <= 0.33"
            f" (with sigma_min read: {np.median(read) / np.median(per):.2f})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
