"""The robot model: an immutable fixed-base serial robot with a TCP. Forward kinematics,
the Jacobian, singularity measures, inverse velocity, resolved-motion-rate control and
inverse kinematics, on Pinocchio, or for a six-axis serial arm of revolute joints (the UR and
spherical-wrist arms) on its URDF's screws, its Pinocchio model built on first use of what
needs it (:mod:`pendant.kinematics.serial`).

Everything is SI: joint values [rad] (revolute) or [m] (prismatic), poses as 4x4 homogeneous
``T_base_tcp`` arrays [m], twists as (vx, vy, vz, wx, wy, wz) [m/s, rad/s] in the base frame.

A :class:`Robot` never changes after loading. Its TCP is part of its value: another tool
gives another robot (:meth:`Robot.with_tool`), which shares the loaded model and costs a
cache lookup once made. So two programs with different tools can be planned on one robot,
from two threads, each getting what it would get alone.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInputError, RobotLoadError, UnknownFrameError, UnreachableError
from .catalog import RobotSpec
from .checks import (
    check_q,
    check_q_floats,
    check_transform,
    check_transform_floats,
    check_twist,
)
from .differential import damped_solve, rate_limited
from .ik import IkPathResult, IkSolver, make_solver
from .ik.base import distance_from_base
from .joints import Joints
from .loading import RobotDefinition, load_definition
from .singularity import Singularity, measure_singularity, six_axis_measures
from .tool import Tool

if TYPE_CHECKING:
    import pinocchio as pin

    from .chain import Chain
    from .serial import SerialChain

__all__ = ["Robot"]

_MAX_VIEWS = 64  # tools kept per loaded robot (each costs a model copy and a recognition)


class Robot:
    """A fixed-base serial robot with a TCP; immutable.

    Build it with :meth:`Robot.load`; change the TCP with :meth:`with_tool`. Every method
    may be called from several threads at once (each thread has its own Pinocchio data).
    """

    __slots__ = (
        "_definition",
        "_joints",
        "_tool",
        "_chain",
        "_solver",
        "_task_rows",
        "_rows",
        "_full_pose",
        "_curvature_bound",
        "_batch",
    )

    def __init__(self, definition: RobotDefinition, tool: Tool):
        if tool.frame not in definition.frame_names:
            raise UnknownFrameError(tool.frame, definition.frame_names)
        along = definition.chain_frames
        if along is not None and tool.frame not in along:
            raise UnknownFrameError(
                tool.frame,
                sorted(along),
                reason=f"frame {tool.frame!r} is on another branch of {definition.name} than "
                f"the chain it was loaded with ({definition.chain_description}); load the "
                f"robot with that frame as its TCP (tcp_frame={tool.frame!r}; pendant "
                f"--tcp {tool.frame}, or TOOL {tool.frame} in a program without --tcp)",
            )
        chain = definition.chain_for(tool)
        joints = definition.joints
        task_rows = _find_task_rows(chain, joints)
        if not task_rows:
            raise UnknownFrameError(
                tool.frame,
                definition.frame_names,
                reason=f"frame {tool.frame!r} of {definition.name} is not moved by any of its "
                f"joints ({', '.join(joints.names)}): a TCP must be",
            )
        init = object.__setattr__
        init(self, "_definition", definition)
        init(self, "_joints", joints)
        init(self, "_tool", tool)
        init(self, "_chain", chain)
        init(self, "_task_rows", task_rows)
        init(self, "_rows", list(task_rows))
        init(self, "_full_pose", len(task_rows) == 6)
        init(self, "_solver", make_solver(chain, joints, task_rows))
        # closed-form arms: FK and the Jacobian of many samples at once by the closed form's
        # product of exponentials (numpy), equal to Pinocchio's to rounding
        init(self, "_batch", getattr(self._solver, "closed_form", None))
        strokes = np.where(joints.revolute, 0.0, np.abs(joints.upper) + np.abs(joints.lower))
        init(self, "_curvature_bound", max(chain.reach_bound() + float(np.sum(strokes)), 1.0))

    def __setattr__(self, name, value):
        raise AttributeError(f"a Robot is immutable; for another TCP use with_tool(...) ({name})")

    def __delattr__(self, name):
        raise AttributeError("a Robot is immutable")

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(
        cls,
        spec: str | Path | RobotSpec,
        *,
        tcp_frame: str | None = None,
        tool: np.ndarray | None = None,
    ) -> Robot:
        """Load a robot by name (``robots/``, e.g. ``"ur5"``, ``"irb120"``, ``"rr_planar"``),
        by the path of a folder with a ``robot.toml``, or by the path of a URDF file.

        Args:
            spec: The robot name or path.
            tcp_frame: Frame to use as the TCP (default: the robot's own, else ``tool0``, else
                the last link).
            tool: Optional 4x4 tool offset ``T_frame_tcp`` [m] from that frame to the TCP.

        Raises:
            RobotLoadError: unknown name (listing the available ones), missing or malformed
                URDF (naming the file and the problem).
            UnknownFrameError: `tcp_frame` is not a frame of the model.
        """
        definition = load_definition(spec, tcp_frame=tcp_frame, tool=tool)
        robot = cls(definition, definition.default_tool)
        definition.views[definition.default_tool] = robot
        return robot

    def with_tool(self, tool: Tool | None) -> Robot:
        """This robot with another TCP (None: the one it was loaded with). The loaded model
        is shared; the robot with a given tool is made once and then reused.

        Raises:
            UnknownFrameError: the tool's frame is not a frame of the model.
        """
        d = self._definition
        tool = d.default_tool if tool is None else tool
        if tool == self._tool:
            return self
        with d.views_lock:
            robot = d.views.get(tool)
        if robot is None:
            robot = Robot(d, tool)  # outside the lock: it takes milliseconds
            with d.views_lock:
                if len(d.views) >= _MAX_VIEWS:
                    d.views.pop(next(k for k in d.views if k != d.default_tool))
                robot = d.views.setdefault(tool, robot)
        return robot

    def with_chain_to(self, frame: str) -> Robot:
        """This robot, or, when `frame` is a frame of a tree-shaped robot on another branch
        than its chain, the same robot loaded with the chain to `frame` (and `frame` as its
        TCP). A frame the robot does not have gives this robot (:meth:`with_tool` says
        what is wrong with it)."""
        d = self._definition
        if d.chain_frames is None or frame in d.chain_frames or frame not in d.frame_names:
            return self
        if d.spec is None:
            return self
        return Robot.load(d.spec, tcp_frame=frame)

    def with_tcp(self, frame: str | None = None, *, tool: np.ndarray | None = None) -> Robot:
        """:meth:`with_tool` for a frame name (default: the current TCP frame) and a 4x4
        offset [m] from it (default: none)."""
        return self.with_tool(Tool(frame or self._tool.frame, np.eye(4) if tool is None else tool))

    # ------------------------------------------------------------------ properties
    @property
    def notes(self) -> tuple[str, ...]:
        """What loading decided that a user should know, one sentence each: the chain chosen
        on a tree-shaped robot, a floating base held fixed. Empty for most robots."""
        return self._definition.notes

    @property
    def chain_frames(self) -> frozenset[str] | None:
        """Tree-shaped robots: the frames a TCP may be on (the chain's); None: any frame."""
        return self._definition.chain_frames

    @property
    def name(self) -> str:
        """Robot name."""
        return self._definition.name

    @property
    def description(self) -> str:
        return self._definition.description

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model of the joints this robot moves (on a tree-shaped robot or with
        locked joints, the reduced model; built on the first call for an arm loaded without
        Pinocchio). Shared: read it, never modify it (for collision geometry built on it,
        :mod:`pendant.workcell.collision`)."""
        return self._definition.model

    @property
    def controller(self):
        """The robot.toml's ``[controller]`` (:class:`~pendant.kinematics.catalog.ControllerSpec`:
        the controller's kind, per-axis signs and zero offsets from the URDF's joints, its
        base frame and flange), or None (no such table, or a URDF loaded without a
        robot.toml)."""
        spec = self._definition.spec
        return spec.controller if spec is not None else None

    @property
    def collision_allowed(self) -> tuple[tuple[str, str], ...]:
        """Pairs of link names the robot.toml's ``[collision] allowed`` exempts from
        self-collision checks."""
        spec = self._definition.spec
        return spec.collision_allowed if spec is not None else ()

    @property
    def urdf_path(self) -> Path | None:
        """The URDF the model was built from, or None."""
        return self._definition.urdf_path

    @property
    def mesh_uris(self) -> tuple[str, ...]:
        """Every visual mesh filename of the URDF, as written."""
        return self._definition.mesh_uris

    @property
    def locked_joints(self) -> dict[str, float]:
        """URDF joints held fixed (not in the joint vector), name -> value [rad or m]."""
        return dict(self._definition.locked_joints)

    @property
    def joints(self) -> Joints:
        """The moving joints: names, kinds, limits and home, as one value."""
        return self._joints

    @property
    def dof(self) -> int:
        """Number of joints moved by the robot."""
        return self._joints.dof

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names as in the URDF, in the order of every joint vector."""
        return self._joints.names

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """'revolute' or 'prismatic' per joint."""
        return self._joints.kinds

    @property
    def revolute(self) -> np.ndarray:
        """(n,) bool: True for revolute joints (values in rad), False for prismatic (m)."""
        return self._joints.revolute

    @property
    def lower_limits(self) -> np.ndarray:
        """(n,) lower position limits [rad or m], read-only."""
        return self._joints.lower

    @property
    def upper_limits(self) -> np.ndarray:
        """(n,) upper position limits [rad or m], read-only."""
        return self._joints.upper

    @property
    def velocity_limits(self) -> np.ndarray:
        """(n,) velocity limits [rad/s or m/s], read-only."""
        return self._joints.velocity

    @property
    def acceleration_limits(self) -> np.ndarray:
        """(n,) acceleration limits [rad/s^2 or m/s^2], read-only."""
        return self._joints.acceleration

    @property
    def home(self) -> np.ndarray:
        """(n,) home configuration [rad or m], read-only."""
        return self._joints.home

    @property
    def tool(self) -> Tool:
        """The TCP: its frame and the offset ``T_frame_tcp`` from it."""
        return self._tool

    @property
    def default_tool(self) -> Tool:
        """The TCP the robot was loaded with."""
        return self._definition.default_tool

    @property
    def tcp_frame(self) -> str:
        """Name of the frame the TCP is attached to."""
        return self._tool.frame

    @property
    def frame_names(self) -> tuple[str, ...]:
        """Every frame of the model (links, joints, fixed frames)."""
        return self._definition.frame_names

    @property
    def task_rows(self) -> tuple[int, ...]:
        """Rows of the 6-row Jacobian (vx vy vz wx wy wz) that the robot controls: all six for
        arms of six or more axes; the position rows it can move for fewer axes."""
        return self._task_rows

    @property
    def full_pose(self) -> bool:
        """True when inverse kinematics solves position and orientation (6 task rows)."""
        return self._full_pose

    @property
    def curvature_bound(self) -> float:
        """M [m]: an upper bound of every |d2 p / dq_i dq_j| of the TCP position p, for any q.

        For revolute joints these are cross products with a lever arm no longer than the
        largest distance from a joint origin to the TCP, itself at most the sum of the link
        lengths (plus prismatic strokes); for prismatic pairs at most 1."""
        return self._curvature_bound

    @property
    def reach_bound(self) -> float:
        """[m] An upper bound of the TCP's distance from the base origin at any joint values
        within the limits (the joint and TCP placements end to end, plus the travel of the
        prismatic joints). Inverse kinematics refuses a target farther than this (plus the
        1e-6 m tolerance) before any arithmetic."""
        return self._solver.reach

    @property
    def solver(self) -> IkSolver:
        """The inverse kinematics of this TCP (closed form or numeric)."""
        return self._solver

    @property
    def closed_form_family(self) -> str | None:
        """Name of the closed-form IK family recognised for this arm, or None (numerical IK)."""
        family = self._solver.family
        return None if family == "numeric" else family

    def mesh_paths(self) -> list[Path]:
        """Files the URDF's visual meshes resolve to (some may be missing)."""
        return self._definition.mesh_paths()

    def check_meshes(self) -> None:
        """Raise if a visual mesh of the URDF cannot be drawn: it is missing, or it is not a
        mesh file pendant reads (see :func:`~pendant.kinematics.catalog.mesh_file_problem`:
        a regular file with a mesh suffix; ``/etc/passwd`` or a FIFO is refused). The
        kinematics do not need meshes; drawing the robot does.

        Raises:
            RobotLoadError: naming the URDF, the mesh URIs, the files they resolve to and
                what is wrong with each.
        """
        import os

        from .catalog import MESH_RULE, mesh_file_problem

        problems = [
            (uri, path, mesh_file_problem(path))
            for uri, path in zip(self.mesh_uris, self.mesh_paths(), strict=True)
        ]
        unusable = [
            (uri, path, why) for uri, path, why in problems if why not in (None, "not found")
        ]
        if unusable:
            listed = "; ".join(
                f"{uri} resolves to {os.path.realpath(path)}, which {why}"
                for uri, path, why in unusable[:5]
            )
            more = f" and {len(unusable) - 5} more" if len(unusable) > 5 else ""
            raise RobotLoadError(
                f"{self.urdf_path}: {len(unusable)} mesh file(s) cannot be drawn: {listed}{more} "
                f"({MESH_RULE})",
                spec=self.name,
            )
        missing = [(uri, path) for uri, path, why in problems if why == "not found"]
        if missing:
            listed = "; ".join(f"{uri} (looked for {path})" for uri, path in missing[:5])
            more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
            raise RobotLoadError(
                f"{self.urdf_path}: {len(missing)} mesh file(s) not found: {listed}{more}. "
                "Set PENDANT_PACKAGE_PATH to the folder holding the package",
                spec=self.name,
            )

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, dof={self.dof}, tcp={self.tcp_frame!r})"

    # ------------------------------------------------------------------ checking input
    def check_q(self, q, argument: str = "q") -> np.ndarray:
        """`q` as a finite (n,) float array of joint values.

        Raises:
            InvalidInputError: another shape, or a value that is not finite.
        """
        return check_q(q, self._joints.dof, self._joints.names, argument)

    def within_limits(self, q, *, tolerance: float = 1e-9) -> bool:
        """True when every joint value is within its position limits."""
        q = self.check_q(q)
        return not self._joints.outside(q, tolerance).size

    def clip(self, q) -> np.ndarray:
        """`q` clamped into the joint position limits."""
        return self._joints.clip(q)

    # ------------------------------------------------------------------ kinematics
    def fk(self, q) -> np.ndarray:
        """Forward kinematics: ``T_base_tcp`` (4x4) at joint values `q` [rad or m]."""
        return self._chain.fk(self.check_q(q))

    def frame_pose(self, q, frame: str) -> np.ndarray:
        """``T_base_frame`` (4x4) of any frame of the model at `q`."""
        q = self.check_q(q)
        if frame not in self._definition.frame_names:
            raise UnknownFrameError(frame, self._definition.frame_names)
        return self._chain.frame_pose_named(q, frame)

    def joint_axes(self, q) -> tuple[np.ndarray, np.ndarray]:
        """The joint axes at `q`: ((n, 3) unit directions, (n, 3) points on them [m]), in the
        base frame (a revolute joint turns positively about its direction)."""
        axes, points = self._chain.joint_axes(self.check_q(q))
        return np.array(axes), np.array(points)

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian at the TCP, 6 x n: rows (vx, vy, vz, wx, wy, wz) in the base
        frame, so that ``[v; w] = J @ qdot`` (the chapter's eq. 3.1); v is the velocity of the
        TCP point itself."""
        return self._chain.jacobian(self.check_q(q)).copy()

    def task_jacobian(self, q) -> np.ndarray:
        """The rows :attr:`task_rows` of :meth:`jacobian`."""
        return self.jacobian(q)[self._rows]

    def sample(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """Poses and task Jacobians at many configurations at once.

        Args:
            Q: (N, n) joint values.

        Returns:
            (tcp, J): (N, 4, 4) poses ``T_base_tcp`` and (N, m, n) task Jacobians.
        """
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != self.dof or not np.all(np.isfinite(Q)):
            raise InvalidInputError(f"expected finite (N, {self.dof}) joint values", argument="Q")
        if self._batch is not None and len(Q) > 1:
            return self._batch.forward_jacobian(Q)  # six rows: a closed form is a 6R arm
        tcp, J6 = self._chain.sample(Q)
        return tcp, (J6 if len(self._rows) == 6 else J6[:, self._rows])

    def fk_positions(self, Q) -> np.ndarray:
        """(N, 3) TCP positions [m] at (N, n) joint values."""
        Q = np.asarray(Q, dtype=float)
        if self._batch is not None and Q.ndim == 2 and len(Q) > 1:
            return self._batch.forward(Q)[:, :3, 3]
        return self._chain.positions(Q)

    # ------------------------------------------------------------------ singularities
    def singularity(self, q) -> Singularity:
        """Singularity measures at `q` over the task directions (see :class:`Singularity`)."""
        q = self.check_q(q)
        chain = self._chain
        J6 = chain.jacobian(q).copy()
        measures = six_axis_measures(*chain.joint_axes(q)) if self._definition.industrial_6r else {}
        return measure_singularity(J6, self._task_rows, measures)

    # ------------------------------------------------------------------ inverse velocity
    def inverse_velocity(
        self, q, v, *, damping: float = 1e-2, threshold: float = 1e-2
    ) -> np.ndarray:
        """Joint rates [rad/s or m/s] that produce the TCP twist `v` at `q`.

        ``J^-1 v`` (the chapter's eq. 3.12) for a square, regular task Jacobian; the
        minimum-norm ``J^+ v`` for redundant arms. Near a singularity (sigma_min below
        `threshold`) the solution is damped least squares with a damping that grows smoothly
        to `damping` at the singularity, so the rates stay bounded by ``|v| / (2 damping)``.

        Args:
            q: Joint values [rad or m].
            v: Twist (vx, vy, vz [m/s], wx, wy, wz [rad/s]) in the base frame, or only the
                :attr:`task_rows` of it. Uncontrolled rows are ignored.
        """
        q = self.check_q(q)
        v = check_twist(v, self._task_rows, "v")
        J = self._chain.jacobian(q)[self._rows]
        return damped_solve(J, v[self._rows], damping, threshold)

    def rmrc_step(
        self,
        q,
        T_desired,
        twist_desired=None,
        *,
        dt: float,
        gain: float = 20.0,
        damping: float = 1e-2,
        respect_limits: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One step of resolved motion rate control (Whitney 1969; the chapter's section 3.3):
        ``qdot = J^+ (xdot_d + K (x_d - x))``.

        The pose error ``x_d - x`` is the position difference [m] and the rotation vector of
        ``R_d R^T`` [rad] in the base frame (the chapter writes Euler-angle differences; those
        are not an angular velocity, the rotation vector is). Joint rates are scaled down
        together to respect the velocity limits, and a joint at a position limit only moves
        away from it, so jogging out of a limit or a singularity always works.

        Args:
            q: Current joint values.
            T_desired: Desired pose ``T_base_tcp`` (4x4).
            twist_desired: Feed-forward twist (6,) [m/s, rad/s], default zero.
            dt: Step duration [s].
            gain: K [1/s].

        Returns:
            (q_next, qdot): joint values after `dt` and the joint rates used.
        """
        q = self.check_q(q)
        Td = check_transform(T_desired, "T_desired")
        xd_dot = (
            np.zeros(6)
            if twist_desired is None
            else check_twist(twist_desired, self._task_rows, "twist_desired")
        )
        if not (math.isfinite(dt) and dt > 0):
            raise InvalidInputError(f"must be a positive duration [s], got {dt}", argument="dt")
        import pinocchio as pin  # jogging: the web pendant has it loaded

        T = self._chain.fk(q)
        err = np.concatenate([Td[:3, 3] - T[:3, 3], pin.log3(Td[:3, :3] @ T[:3, :3].T)])
        qdot = self.inverse_velocity(q, xd_dot + gain * err, damping=damping)
        j = self._joints
        if respect_limits:
            qdot = rate_limited(q, qdot, j.lower, j.upper, j.velocity)
        q_next = q + qdot * dt
        if respect_limits:
            q_next = j.clip(q_next)
        return q_next, qdot

    # ------------------------------------------------------------------ inverse kinematics
    def ik(
        self, T_target, seed=None, *, restarts: int = 50, max_iterations: int = 100
    ) -> np.ndarray:
        """Joint values within the limits that put the TCP at `T_target`, nearest to `seed`.

        Arms with fewer than six axes solve the position only (the translation of
        `T_target`). Closed-form solutions are used where the arm's geometry is recognised
        (UR family, spherical-wrist arms), Newton-Raphson with damped least squares otherwise,
        from the seed first and then from random restarts.

        Every answer is verified: forward kinematics at the returned joint values puts the
        TCP within 1e-6 m and 1e-6 rad of `T_target` (position only below six axes), or
        there is no answer. A target farther from the base than :attr:`reach_bound` is
        unreachable without any computation, however far (1e200 m, the largest float); tiny
        coordinates (1e-300 m, subnormals) are ordinary numbers, solved as a position that
        close to the base origin is; non-finite ones are invalid.

        Args:
            T_target: ``T_base_tcp`` (4x4) [m].
            seed: Joint values to stay near (default :attr:`home`).
            restarts: Random restarts allowed when the seed does not converge.

        Raises:
            InvalidInputError: `T_target` is not a finite 4x4 pose (or `seed` not finite
                joint values).
            UnreachableError: no solution within the joint limits; carries the residual.
        """
        joints = self._joints
        if seed is None:
            seed = joints.home
        # the fast path (closed forms: checks, search and FK in one generated function);
        # None leaves everything, the error messages too, to the general path below
        q = self._solver.try_solve(T_target, seed)
        if q is not None:
            return q
        T, floats = check_transform_floats(T_target, "T_target")
        seed, seed_floats = check_q_floats(seed, joints.dof, joints.names, "seed")
        q = self._solver.solve_floats(
            T, floats, seed, seed_floats, restarts=restarts, max_iterations=max_iterations
        )
        if q is None:
            raise self._unreachable(T, seed)
        return q

    def ik_solutions(self, T_target, *, seeds: int = 200) -> list[np.ndarray]:
        """The distinct solutions (branches) for `T_target` within limits: all of them for a
        closed-form arm, those found from `seeds` random seeds otherwise. Each branch appears
        once (joint values differing by 2 pi count as the same branch); sorted. Each is
        verified as :meth:`ik`'s answer is; none for a target beyond :attr:`reach_bound`."""
        return self._solver.solutions(check_transform(T_target, "T_target"), seeds=seeds)

    def ik_path(self, T_path, seed) -> IkPathResult:
        """Inverse kinematics at every sample of a path, each warm-started from the previous
        one so that the arm stays on one branch (what keeps a LIN on one configuration).

        Closed-form arms solve all samples at once and follow, sample to sample, the branch
        nearest to the previous one (computing that one branch alone where no other comes
        near it); other arms use Newton from the previous sample. Revolute joints are
        unwrapped along the path (no 2 pi jumps). The path stops at the first sample without
        a solution within limits. Every sample returned is verified as :meth:`ik`'s answer
        is (closed forms: by a vectorised forward kinematics with the Jacobian, about 0.6 us
        a sample, whose poses and Jacobians the result carries: ``tcp``, ``jacobian``); a
        sample beyond :attr:`reach_bound` ends the path as 'unreachable'.

        Args:
            T_path: (N, 4, 4) TCP poses [m].
            seed: Joint values the path starts from (the first sample is solved nearest it).
        """
        T_path = np.asarray(T_path, dtype=float)
        if T_path.ndim != 3 or T_path.shape[1:] != (4, 4) or not np.all(np.isfinite(T_path)):
            raise InvalidInputError("expected finite (N, 4, 4) poses", argument="T_path")
        return self._solver.solve_path(T_path, self.check_q(seed, "seed"))

    def check_reach(self, T_target, argument: str = "T_target") -> np.ndarray:
        """`T_target` as a checked 4x4 pose whose position is within :attr:`reach_bound` of
        the base (a pose within it may still be out of reach: :meth:`ik` says).

        Raises:
            InvalidInputError: not a finite 4x4 pose.
            UnreachableError: farther from the base than the arm reaches.
        """
        T = check_transform(T_target, argument)
        if self._solver.beyond_reach(T):
            raise self._beyond_reach(T)
        return T

    def _beyond_reach(self, T) -> UnreachableError:
        distance = distance_from_base(T)
        return UnreachableError(
            f"{self.name}: the target is {distance:.6g} m from the base, beyond the arm's "
            f"reach ({self.reach_bound:.3f} m at most)",
            position_error=distance - self.reach_bound,
        )

    def _unreachable(self, T, seed) -> UnreachableError:
        if self._solver.beyond_reach(T):
            return self._beyond_reach(T)  # without a best attempt: the answer is known
        numeric = getattr(self._solver, "numeric", self._solver)
        best, dp, dr = numeric.best_attempt(T, seed)
        return UnreachableError(
            f"{self.name}: no joint solution within limits reaches the target "
            f"(x={T[0, 3] * 1e3:.1f} y={T[1, 3] * 1e3:.1f} z={T[2, 3] * 1e3:.1f} mm)",
            position_error=dp,
            orientation_error=dr,
            best_q=best,
        )


def _find_task_rows(chain: Chain | SerialChain, joints: Joints) -> tuple[int, ...]:
    """The rows of the Jacobian that some joint moves (at 16 configurations spread over the
    limits); below six axes, only position rows (or, when no joint moves the TCP point, as
    many rotation rows as there are joints). None: the TCP is fixed to the base."""
    lo = np.where(np.isfinite(joints.lower), joints.lower, -math.pi)
    hi = np.where(np.isfinite(joints.upper), joints.upper, math.pi)
    # a Kronecker sequence (the fractional parts of k sqrt(p)): numpy.random costs 10 ms of
    # import at start-up
    alpha = np.sqrt([2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37][: joints.dof] + [41] * 99)
    alpha = alpha[: joints.dof] % 1.0
    peak = np.zeros(6)
    for k in range(1, 17):
        J = chain.jacobian(lo + (0.5 + k * alpha) % 1.0 * (hi - lo))
        peak = np.maximum(peak, np.abs(J).max(axis=1))
    moving = [i for i in range(6) if peak[i] > 1e-9]
    if joints.dof < 6:
        # a TCP on the axis of its only joints turns without travelling: its rotation rows
        moving = [i for i in moving if i < 3] or moving[: joints.dof]
    return tuple(moving)
