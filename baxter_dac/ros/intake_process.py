"""The controller's intake in a process of its own: the FollowJointTrajectory action and the parameter services.

Why a process: rclpy decodes an action goal or a service request inside its executor before any
callback of ours runs (a 100 000-point goal: 1.7 s; a SetParameters request of 20 000 entries: 0.36 s),
with the GIL held for ~0.1 s stretches, so in the controller's process such a message stopped the
control loop whatever thread decoded it. Here the decode happens in this process (niced); the
controller receives only what passed the size checks:

* goals that pass the goal-time checks (:func:`baxter_dac.ros.goal_check.goal_refusal`: names, point
  count ≤ ``supervisor.max_trajectory_points``, multi-DOF part, tolerances), as bytes;
* parameter requests (``describe/get/get_types/list/set/set_atomically``, served under the controller's
  own name, so ``ros2 param`` works unchanged) of at most :data:`MAX_PARAM_ENTRIES` entries and
  :data:`MAX_PARAM_REQUEST_BYTES` bytes; a larger one is answered here, refused with the reason.

The relay is a ``multiprocessing`` connection of pickled tuples: to the controller ``("goal", id, bytes)``,
``("cancel", id)``, ``("param", id, kind, bytes)``; back ``("feedback", id, bytes)``,
``("result", id, status, code, text)``, ``("param_result", id, bytes)``. The process ends when the
pipe closes (the controller stopped) or its parent dies.
"""

from __future__ import annotations

import os
import signal
import sys

from baxter_dac.goal import Tolerances
from baxter_dac.ros.goal_check import goal_refusal
from baxter_model.ros.env import PARENT_PID_VAR, die_with_parent

POLL_PERIOD_S = 0.005  # [s] longest wait for the executor, and for the pipe while an answer is awaited
INTAKE_NICE = 10  # this process yields the CPU to the control loop
MAX_PARAM_ENTRIES = 256  # names or parameters in one parameter request, at most
MAX_PARAM_REQUEST_BYTES = 1 << 20  # [bytes] serialized parameter request, at most
PARAM_KINDS = ("describe_parameters", "get_parameters", "get_parameter_types", "list_parameters",
               "set_parameters", "set_parameters_atomically")


def _entries(kind: str, request: object) -> int:
    if kind in ("set_parameters", "set_parameters_atomically"):
        return len(request.parameters)
    if kind == "list_parameters":
        return len(request.prefixes)
    return len(request.names)


def _refusal(kind: str, request: object, response: object, why: str) -> object:
    """The answer to a refused parameter request: every set refused with ``why``, nothing got."""
    from rcl_interfaces.msg import SetParametersResult

    if kind == "set_parameters":
        response.results = [SetParametersResult(successful=False, reason=why)] * len(request.parameters)
    elif kind == "set_parameters_atomically":
        response.result = SetParametersResult(successful=False, reason=why)
    return response


def serve(conn: object, fqn: str, node_name: str, namespace: str, action: dict | None) -> None:
    """Serve the intake until the pipe closes (the target of the controller's child process).

    Args:
        conn: the pipe to the controller.
        fqn: the controller's fully qualified name (the services and the action live under it).
        node_name: this process's node name.
        namespace: its namespace (the controller's).
        action: ``{"limit": max points, "defaults": Tolerances fields}``, or None for no action server.

    """
    import rclpy
    from rcl_interfaces import srv
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_parameters
    from rclpy.serialization import deserialize_message, serialize_message
    from rclpy.signals import SignalHandlerOptions
    from rclpy.task import Future

    os.environ[PARENT_PID_VAR] = str(os.getppid())  # its parent is the controller (not the runner it inherited)
    die_with_parent()
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(node_name, namespace=namespace)
    waiting: dict[object, tuple[object, Future]] = {}  # id -> (goal handle or None, future of the answer)
    canceled: set[bytes] = set()
    counter = [0]
    closed = [False]

    def send(item: tuple) -> bool:
        try:
            conn.send(item)
            return True
        except (BrokenPipeError, OSError):
            closed[0] = True
            return False

    def param_service(kind: str, srv_type: type) -> None:
        async def call(request: object, response: object) -> object:
            n = _entries(kind, request)
            data = serialize_message(request)
            if n > MAX_PARAM_ENTRIES or len(data) > MAX_PARAM_REQUEST_BYTES:
                why = (f"parameter request refused: {n} entries, {len(data)} bytes (at most {MAX_PARAM_ENTRIES} "
                       f"entries and {MAX_PARAM_REQUEST_BYTES} bytes)")
                node.get_logger().warning(why, throttle_duration_sec=1.0)
                return _refusal(kind, request, response, why)
            counter[0] += 1
            rid = counter[0]
            done = Future()
            waiting[rid] = (None, done)
            if not send(("param", rid, kind, data)):
                return _refusal(kind, request, response, "the controller is stopping")
            answer = await done
            waiting.pop(rid, None)
            if answer is None:
                return _refusal(kind, request, response, "the controller could not apply this request (see its log)")
            return deserialize_message(answer, srv_type.Response)

        node.create_service(srv_type, f"{fqn}/{kind}", call, qos_profile=qos_profile_parameters)

    for kind in PARAM_KINDS:
        param_service(kind, getattr(srv, "".join(w.capitalize() for w in kind.split("_"))))

    if action is not None:
        from control_msgs.action import FollowJointTrajectory
        from rclpy.action import ActionServer, CancelResponse, GoalResponse

        tol = Tolerances(**action["defaults"])
        limit = int(action["limit"])
        Result = FollowJointTrajectory.Result

        def on_goal(goal: FollowJointTrajectory.Goal) -> GoalResponse:
            reason = goal_refusal(goal, limit, tol, allow_partial_joints_goal=bool(action.get("partial", False)))
            if reason is not None:
                node.get_logger().error(f"follow_joint_trajectory: goal rejected: {reason}")
                return GoalResponse.REJECT
            return GoalResponse.ACCEPT

        async def execute(handle: object) -> object:
            gid = bytes(handle.goal_id.uuid)
            done = Future()
            waiting[gid] = (handle, done)
            if not send(("goal", gid, serialize_message(handle.request))):
                done.set_result(("aborted", Result.INVALID_GOAL, "the controller is stopping"))
            status, code, text = await done
            waiting.pop(gid, None)
            {"succeeded": handle.succeed, "canceled": handle.canceled}.get(status, handle.abort)()
            return Result(error_code=code, error_string=text)

        ActionServer(node, FollowJointTrajectory, f"{fqn}/follow_joint_trajectory", execute_callback=execute,
                     goal_callback=on_goal, cancel_callback=lambda _h: CancelResponse.ACCEPT)

    def poll(wait_s: float) -> None:
        try:
            if not conn.poll(wait_s):
                return
            while conn.poll():
                kind, key, *rest = conn.recv()
                entry = waiting.get(key)
                if entry is None:
                    continue
                handle, done = entry
                if kind == "feedback":
                    handle.publish_feedback(deserialize_message(rest[0], FollowJointTrajectory.Feedback))
                elif kind in ("result", "param_result") and not done.done():
                    done.set_result(tuple(rest) if kind == "result" else rest[0])
            for key, (handle, _done) in list(waiting.items()):
                if handle is not None and handle.is_cancel_requested and key not in canceled:
                    canceled.add(key)
                    send(("cancel", key))
        except (EOFError, OSError):
            closed[0] = True
        if closed[0]:
            for _key, (handle, done) in list(waiting.items()):
                if not done.done():
                    # -1: FollowJointTrajectory.Result.INVALID_GOAL
                    done.set_result(None if handle is None else ("aborted", -1, "the controller stopped"))

    ex = SingleThreadedExecutor()
    ex.add_node(node)
    reported: set[str] = set()
    try:
        while rclpy.ok() and not closed[0]:
            try:
                # The pipe is read here, not from a timer: while a request awaits its answer, rclpy's spin_once
                # runs that pending task first and returns before its timers are ever checked.
                ex.spin_once(timeout_sec=POLL_PERIOD_S)
                poll(POLL_PERIOD_S if waiting else 0.0)
            except Exception as exc:  # noqa: BLE001 - a malformed request drops that request, not the server
                key = f"{type(exc).__name__}: {exc}"
                if key not in reported and len(reported) < 100:
                    reported.add(key)
                    print(f"intake process: a request was dropped: {key}", file=sys.stderr, flush=True)
        for _ in range(20):  # the answers to what the stop ended
            ex.spin_once(timeout_sec=0.01)
    finally:
        ex.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown()


def main(argv: list[str] | None = None) -> int:
    """The child's entry point: ``python -m baxter_dac.ros.intake_process JSON`` (started by ``Intake``, niced)."""
    import json
    import multiprocessing.connection

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the controller stops this process by closing the pipe
    args = json.loads((sys.argv[1:] if argv is None else argv)[0])
    conn = multiprocessing.connection.Connection(int(args["fd"]))
    serve(conn, args["fqn"], args["node_name"], args["namespace"], args["action"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
