"""``control_msgs/action/FollowJointTrajectory`` server of the controller node (MoveIt, rqt).

Semantics of ros2_controllers' joint_trajectory_controller, on top of the loop core:

* goal validation: the 7 right-arm joints (any order, no others), 1 to ``supervisor.max_trajectory_points``
  points, no multi-DOF part, valid tolerances (rejected at once); values, times and limits checked in the worker thread
  (off the control path), then by :meth:`TrackingLoop.set_trajectory` (a goal that ends in the past or
  starts too late aborts with OLD_HEADER_TIMESTAMP / INVALID_GOAL);
* tolerances: :mod:`baxter_dac.goal` (0 keeps the default, −1 erases); a violation aborts with
  PATH_TOLERANCE_VIOLATED or GOAL_TOLERANCE_VIOLATED and the arm holds its measured position;
* a supervisor HOLD during a goal aborts it with PATH_TOLERANCE_VIOLATED and the supervisor's reason; after the
  HOLD the arm holds where it was (the aborted goal is not resumed);
* cancel: the goal ends CANCELED and the arm holds its measured position (a 1-point trajectory, tracked by
  the law in torque mode, as joint_trajectory_controller does);
* a new goal, or a trajectory on the topic, preempts the running goal (aborted, reason given);
* feedback (desired, actual, error) at ``state_publish_rate_hz``.

The coroutine of each goal waits on an rclpy future that the control period resolves, so nothing
blocks the executor.

With ``action.own_process`` (the default) the rclpy action server runs in the intake process
(:mod:`baxter_dac.ros.intake_process`), where rclpy decodes goals of any size; this class then
receives the goals that passed the goal-time checks through a pipe and answers through it, and the
semantics above are the same.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses

import numpy as np
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.task import Future
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from baxter_dac.goal import GoalMonitor, GoalStatus, Tolerances
from baxter_dac.loop import Mode
from baxter_dac.ros.convert import trajectory_from_msg
from baxter_dac.ros.goal_check import goal_refusal, merged_tolerances
from baxter_dac.trajectory import JointTrajectory
from baxter_model.errors import BaxterDacError
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros.stamps import s_to_duration, stamp_to_s

Result = FollowJointTrajectory.Result


@dataclasses.dataclass
class _Job:
    handle: object
    done: Future | None  # in-process goals: resolved with (status, code, text); relayed goals: None
    conversion: concurrent.futures.Future  # -> (goal, tolerances, JointTrajectory)
    tolerances: Tolerances | None = None
    monitor: GoalMonitor | None = None


PREEMPTED = "Current goal preempted by new incoming action."  # joint_trajectory_controller's text


class _RelayedHandle:
    """A goal of the action process: the parts of rclpy's ServerGoalHandle this server uses."""

    def __init__(self, gid: bytes, send: object) -> None:
        self.gid = gid
        self._send = send
        self.request: FollowJointTrajectory.Goal | None = None  # set when decoded
        self.is_cancel_requested = False

    def publish_feedback(self, fb: FollowJointTrajectory.Feedback) -> None:
        self._send(("feedback", self.gid, serialize_message(fb)))


def _decode(data: bytes, defaults: Tolerances, hold_q: np.ndarray | None) -> tuple:
    """Worker thread: a relayed goal's message, tolerances and trajectory (raises BaxterDacError)."""
    goal = deserialize_message(data, FollowJointTrajectory.Goal)
    return _convert(goal, defaults, hold_q)


def _convert(goal: FollowJointTrajectory.Goal, defaults: Tolerances, hold_q: np.ndarray | None) -> tuple:
    """(goal, tolerances, fallback reason, trajectory); a partial goal's other joints held at ``hold_q`` [rad]."""
    msg = goal.trajectory
    missing = [j for j in JOINT_NAMES if j not in msg.joint_names]
    if missing and hold_q is not None:  # allow_partial_joints_goal: complete every point (JTC's fill_partial_goal)
        msg = JointTrajectoryMsg(header=msg.header, joint_names=[*msg.joint_names, *missing])
        extra = [float(hold_q[JOINT_NAMES.index(j)]) for j in missing]
        for p in goal.trajectory.points:
            msg.points.append(JointTrajectoryPoint(
                positions=[*p.positions, *extra],
                velocities=[*p.velocities, *([0.0] * len(missing))] if len(p.velocities) else [],
                accelerations=[*p.accelerations, *([0.0] * len(missing))] if len(p.accelerations) else [],
                time_from_start=p.time_from_start))
    return (goal, *merged_tolerances(goal, defaults), trajectory_from_msg(msg))


def _point(q: np.ndarray, qd: np.ndarray) -> JointTrajectoryPoint:
    return JointTrajectoryPoint(positions=[float(x) for x in q], velocities=[float(x) for x in qd])


class FollowJointTrajectoryServer:
    """The action server; the node calls :meth:`on_period` after each loop update.

    Args:
        node: the controller node (its ``loop``, ``values``, ``_validator`` and logger are used).
        defaults: the default tolerances (``action.*`` parameters).

    """

    def __init__(self, node: object, defaults: Tolerances, intake: object = None, partial: bool = False) -> None:
        """Create the server ``~/follow_joint_trajectory``: in the intake process when ``intake`` is given."""
        self.node = node
        self.defaults = defaults
        self.partial = partial  # allow_partial_joints_goal
        self._pending: list[_Job] = []
        self.active: _Job | None = None
        self.server = None
        self.intake = intake
        self._relayed: dict[bytes, _Job] = {}
        if intake is not None:
            intake.on_action = self._on_relayed
            return
        name = f"{node.get_fully_qualified_name()}/follow_joint_trajectory"
        self.server = ActionServer(node, FollowJointTrajectory, name, execute_callback=self._execute,
                                   goal_callback=self._on_goal,
                                   cancel_callback=lambda _h: CancelResponse.ACCEPT)

    # ----- goals relayed by the intake process -----
    def _on_relayed(self, item: tuple) -> None:
        kind, gid, *rest = item
        if kind == "goal":
            handle = _RelayedHandle(gid, self._send)
            job = _Job(handle, None, self.node.inbox.submit(_decode, rest[0], self.defaults, self._hold_q()))
            self._relayed[gid] = job
            self._pending.append(job)
        elif kind == "cancel" and gid in self._relayed:
            self._relayed[gid].handle.is_cancel_requested = True
        elif kind == "lost":
            for job in list(self._relayed.values()):
                self._finish(job, "aborted", Result.INVALID_GOAL, "the intake process ended")

    def _hold_q(self) -> np.ndarray | None:
        """[rad] (7,) where a partial goal's other joints stay: the measured position now (None: not partial)."""
        if not self.partial:
            return None
        state = self.node.loop.measured
        return None if state is None else np.array(state[0], dtype=float)

    def _send(self, item: tuple) -> None:
        if self.intake is not None:
            self.intake.send(item)

    # ----- goal intake -----
    def _on_goal(self, goal: FollowJointTrajectory.Goal) -> GoalResponse:
        reason = goal_refusal(goal, int(self.node.values["supervisor.max_trajectory_points"]), self.defaults,
                              self.node._now(), self.partial)
        if reason is not None:
            self.node.log_line("error", f"follow_joint_trajectory: goal rejected: {reason}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def _execute(self, handle: object) -> Result:
        goal = handle.request
        done = Future()
        job = _Job(handle, done, self.node.inbox.submit(_convert, goal, self.defaults, self._hold_q()))
        self._pending.append(job)
        status, code, text = await done
        if status == "succeeded":
            handle.succeed()
        elif status == "canceled":
            handle.canceled()
        else:
            handle.abort()
        return Result(error_code=code, error_string=text)

    def _finish(self, job: _Job, status: str, code: int, text: str = "") -> None:
        if job.done is None:  # relayed
            if self._relayed.pop(job.handle.gid, None) is not None:
                self._send(("result", job.handle.gid, status, code, text))
            else:
                text = ""  # already ended: not reported twice
        elif not job.done.done():
            job.done.set_result((status, code, text))
        else:
            text = ""  # already ended: not reported twice
        if text:
            self.node.log_line("warning", f"follow_joint_trajectory: {status}: {text}")
        if self.active is job:
            self.active = None

    def preempt(self, why: str) -> None:
        """Abort the running goal (a trajectory came on the topic)."""
        if self.active is not None:
            self._finish(self.active, "aborted", Result.INVALID_GOAL, why)

    # ----- each period -----
    def on_period(self, now: float, out: object) -> None:
        """Start converted goals, watch the running one, publish feedback."""
        loop = self.node.loop
        for job in list(self._pending):
            if not job.conversion.done():
                continue
            self._pending.remove(job)
            try:
                goal, job.tolerances, fallback, traj = job.conversion.result()
                if fallback:  # as joint_trajectory_controller: invalid goal tolerances, the defaults instead
                    self.node.log_line("error", f"follow_joint_trajectory: {fallback}")
                job.handle.request = goal
                stamp = stamp_to_s(goal.trajectory.header.stamp)
                line = loop.set_trajectory(traj, stamp, now)
            except BaxterDacError as exc:
                code = Result.OLD_HEADER_TIMESTAMP if "ended" in str(exc) else Result.INVALID_GOAL
                self._finish(job, "aborted", code, str(exc))
                continue
            except Exception as exc:  # noqa: BLE001 - a malformed goal must not end the node
                self._finish(job, "aborted", Result.INVALID_GOAL, f"invalid trajectory: {exc}")
                continue
            if self.active is not None:
                self._finish(self.active, "aborted", Result.INVALID_GOAL, PREEMPTED)
            start = now if stamp <= 0.0 else stamp
            job.monitor = GoalMonitor(job.tolerances, start + traj.end_time)
            self.active = job
            self.node.log_line("info", f"follow_joint_trajectory: {line}")
        job = self.active
        if job is None:
            return
        measured = loop.measured
        if job.handle.is_cancel_requested:
            self._hold(now)
            self._finish(job, "canceled", Result.SUCCESSFUL, "")
            return
        if loop.mode == Mode.HOLD:
            self._hold(now)  # the aborted goal is not resumed when the supervisor leaves HOLD
            self._finish(job, "aborted", Result.PATH_TOLERANCE_VIOLATED, f"supervisor HOLD: {loop.reason}")
            return
        if not out.stepped or measured is None:
            return
        q, qd = measured
        status, text = job.monitor.check(now, q, qd, out.q_r, out.qd_r)
        if self.node.feedback_due():
            fb = FollowJointTrajectory.Feedback(joint_names=list(JOINT_NAMES), desired=_point(out.q_r, out.qd_r),
                                                actual=_point(q, qd), error=_point(out.q_r - q, out.qd_r - qd))
            fb.header.stamp = self.node.get_clock().now().to_msg()
            fb.desired.time_from_start = s_to_duration(max(0.0, now - loop.traj_start))
            job.handle.publish_feedback(fb)
        if status == GoalStatus.SUCCEEDED:
            self._finish(job, "succeeded", Result.SUCCESSFUL, "")
        elif status != GoalStatus.RUNNING:
            self._hold(now)
            self._finish(job, "aborted", status.value, text)

    def _hold(self, now: float) -> None:
        """Hold the measured position (a 1-point trajectory from now)."""
        measured = self.node.loop.measured
        if measured is not None:
            self.node.loop.set_trajectory(JointTrajectory([0.0], [measured[0]]), 0.0, now, internal=True)

    def shutdown(self) -> None:
        """Abort every goal (the node stops); the action process ends when its pipe closes."""
        for job in [*self._pending, *([self.active] if self.active else [])]:
            self._finish(job, "aborted", Result.INVALID_GOAL, "the controller is stopping")
        if self.server is not None:
            self.server.destroy()
