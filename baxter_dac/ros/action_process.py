"""The FollowJointTrajectory action server in a process of its own, relayed to the controller over a pipe.

Why a process: rclpy decodes an action goal inside its executor before any callback of ours runs
(about 17 µs a point, 1.7 s for 100 000 points, with the GIL held for ~0.1 s stretches), so in the
controller's process a huge goal stopped the control loop whatever thread decoded it. Here that
decode happens in this process; the controller receives only goals that passed the checks made at
goal time (:func:`baxter_dac.ros.follow_joint_trajectory.goal_refusal`: names, point count,
multi-DOF part, tolerances), as bytes of at most ``supervisor.max_trajectory_points`` points.

The relay (``multiprocessing`` connection, pickled tuples):

* to the controller: ``("goal", id, bytes)``, ``("cancel", id)``;
* from the controller: ``("feedback", id, bytes)``, ``("result", id, status, code, text)``.

The process ends when the pipe closes (the controller stopped) or its parent dies.
"""

from __future__ import annotations

import os
import signal
import sys

POLL_PERIOD_S = 0.005  # [s] how often the pipe is read here
ACTION_NICE = 10  # this process yields the CPU to the control loop


def serve(conn: object, action_name: str, node_name: str, namespace: str, limit: int, defaults: dict) -> None:
    """Run the action server until the pipe closes (the target of the controller's child process)."""
    import rclpy
    from control_msgs.action import FollowJointTrajectory
    from rclpy.action import ActionServer, CancelResponse, GoalResponse
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.serialization import deserialize_message, serialize_message
    from rclpy.signals import SignalHandlerOptions
    from rclpy.task import Future

    from baxter_dac.goal import Tolerances
    from baxter_dac.ros.env import PARENT_PID_VAR, die_with_parent
    from baxter_dac.ros.goal_check import goal_refusal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the controller stops this process by closing the pipe
    os.environ[PARENT_PID_VAR] = str(os.getppid())  # its parent is the controller (not the runner it inherited)
    die_with_parent()
    try:
        os.nice(ACTION_NICE)  # decoding a huge goal must not take the CPU from the control loop
    except OSError:
        pass
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(node_name, namespace=namespace)
    tol = Tolerances(**defaults)
    waiting: dict[bytes, tuple[object, Future]] = {}
    canceled: set[bytes] = set()
    Result = FollowJointTrajectory.Result

    def on_goal(goal: FollowJointTrajectory.Goal) -> GoalResponse:
        reason = goal_refusal(goal, limit, tol)
        if reason is not None:
            node.get_logger().error(f"follow_joint_trajectory: goal rejected: {reason}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def execute(handle: object) -> object:
        gid = bytes(handle.goal_id.uuid)
        done = Future()
        waiting[gid] = (handle, done)
        conn.send(("goal", gid, serialize_message(handle.request)))
        status, code, text = await done
        waiting.pop(gid, None)
        {"succeeded": handle.succeed, "canceled": handle.canceled}.get(status, handle.abort)()
        return Result(error_code=code, error_string=text)

    ActionServer(node, FollowJointTrajectory, action_name, execute_callback=execute, goal_callback=on_goal,
                 cancel_callback=lambda _h: CancelResponse.ACCEPT)
    closed = [False]

    def poll() -> None:
        try:
            while conn.poll():
                kind, gid, *rest = conn.recv()
                entry = waiting.get(gid)
                if entry is None:
                    continue
                handle, done = entry
                if kind == "feedback":
                    handle.publish_feedback(deserialize_message(rest[0], FollowJointTrajectory.Feedback))
                elif kind == "result" and not done.done():
                    done.set_result(tuple(rest))
            for gid, (handle, _done) in list(waiting.items()):
                if handle.is_cancel_requested and gid not in canceled:
                    canceled.add(gid)
                    conn.send(("cancel", gid))
        except (EOFError, OSError):
            closed[0] = True
            for _gid, (_handle, done) in list(waiting.items()):
                if not done.done():
                    done.set_result(("aborted", Result.INVALID_GOAL, "the controller stopped"))

    node.create_timer(POLL_PERIOD_S, poll)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    reported: set[str] = set()
    try:
        for _ in iter(lambda: rclpy.ok() and not closed[0], False):
            try:
                ex.spin_once(timeout_sec=0.05)
            except Exception as exc:  # noqa: BLE001 - a malformed request drops that request, not the server
                key = f"{type(exc).__name__}: {exc}"
                if key not in reported and len(reported) < 100:
                    reported.add(key)
                    print(f"follow_joint_trajectory process: a request was dropped: {key}", file=sys.stderr,
                          flush=True)
        for _ in range(20):  # the results of goals ended by the stop
            ex.spin_once(timeout_sec=0.01)
    finally:
        ex.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown()
