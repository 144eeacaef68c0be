"""The controller's side of its intake process (:mod:`baxter_dac.ros.intake_process`).

:class:`Intake` starts the child process and reads the pipe from a timer of the controller node. It
hands goals and cancel requests to the action server
(:class:`~baxter_dac.ros.follow_joint_trajectory.FollowJointTrajectoryServer`) and answers parameter
requests with rclpy's own parameter-service logic on the controller node (the child bounds their
size, so decoding one here is short).
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing.connection
import queue
import socket
import subprocess
import sys
import threading
import weakref
from collections.abc import Callable

import numpy as np
from rcl_interfaces import srv
from rclpy.parameter_service import ParameterService
from rclpy.serialization import deserialize_message, serialize_message

from baxter_dac.ros import intake_process

SEND_QUEUE = 256  # items queued for the child at most
MAX_ITEMS_PER_POLL = 32  # relayed items handled per timer call at most (the rest wait 10 ms)
_TYPES = {kind: getattr(srv, "".join(w.capitalize() for w in kind.split("_"))) for kind in intake_process.PARAM_KINDS}


class _ParameterLogic(ParameterService):
    """rclpy's parameter-service callbacks on ``node``, without creating the services (the child serves them)."""

    def __init__(self, node: object) -> None:  # noqa: D107 - the parent's __init__ would create services
        self._node_weak_ref = weakref.ref(node)


class Intake:
    """The intake process of ``node``; ``action`` (``{"limit", "defaults"}``) or None for parameters only.

    Attributes:
        on_action: called with each goal or cancel message of the child (set by the action server).
        lost: the child ended (its pipe closed).

    """

    def __init__(self, node: object, action: dict | None) -> None:
        """Start the child process."""
        self.node = node
        self.on_action: Callable[[tuple], None] | None = None
        self.lost = False
        self._params = _ParameterLogic(node)
        # A plain child process, niced from its first instruction and importing only what it serves (a
        # multiprocessing spawn re-imports the controller's whole module tree, un-niced, while the loop runs);
        # the relay is a multiprocessing Connection over a socket pair.
        ours, theirs = socket.socketpair()
        self._conn = multiprocessing.connection.Connection(ours.detach())
        args = {"fd": theirs.fileno(), "fqn": node.get_fully_qualified_name(), "node_name": f"{node.get_name()}_intake",
                "namespace": node.get_namespace(), "action": None}
        if action is not None:
            defaults = {k: np.asarray(v).tolist() if np.ndim(v) else float(v)
                        for k, v in dataclasses.asdict(action["defaults"]).items()}
            args["action"] = {"limit": int(action["limit"]), "partial": bool(action.get("partial", False)),
                              "defaults": defaults}
        self._proc = subprocess.Popen(
            ["nice", "-n", str(intake_process.INTAKE_NICE), sys.executable, "-m", "baxter_dac.ros.intake_process",
             json.dumps(args)], pass_fds=(theirs.fileno(),))
        theirs.close()
        # Sends go through a thread with a bounded queue: the control thread never blocks on a busy child
        # (feedback is dropped when the queue is full; results and answers wait for room).
        self._out: queue.Queue = queue.Queue(maxsize=SEND_QUEUE)
        self._sender = threading.Thread(target=self._send_loop, name="intake-send", daemon=True)
        self._sender.start()

    def poll(self) -> None:
        """Take what the child relayed (the node's intake timer calls this)."""
        if self.lost:
            return
        try:
            for _ in range(MAX_ITEMS_PER_POLL):
                if not self._conn.poll():
                    break
                item = self._conn.recv()
                if item[0] == "param":
                    self._param(*item[1:])
                elif self.on_action is not None:
                    self.on_action(item)
        except (EOFError, OSError):
            self.lost = True
            self.node.get_logger().error("intake process ended: follow_joint_trajectory and the parameter services "
                                         "are no longer served (the topic interface still works)")
            if self.on_action is not None:
                self.on_action(("lost", None))

    def _param(self, rid: int, kind: str, data: bytes) -> None:
        """Answer one relayed parameter request (a request rclpy cannot apply is answered None: refused)."""
        srv_type = _TYPES[kind]
        try:
            request = deserialize_message(data, srv_type.Request)
            if kind == "set_parameters" and len(request.parameters) > 1:
                # all or none: one by one, the gain rule's interval let the first gain through and refused the rest
                atomic = self._params._set_parameters_atomically_callback(
                    srv.SetParametersAtomically.Request(parameters=request.parameters),
                    srv.SetParametersAtomically.Response())
                response = srv_type.Response(results=[atomic.result] * len(request.parameters))
            else:
                response = getattr(self._params, f"_{kind}_callback")(request, srv_type.Response())
            answer = serialize_message(response)
        except Exception as exc:  # noqa: BLE001 - a malformed request must not leave the client waiting
            self.node.get_logger().warning(f"parameter request refused: {type(exc).__name__}: {exc}",
                                           throttle_duration_sec=1.0)
            answer = None
        self.send(("param_result", rid, answer))

    def send(self, item: tuple) -> None:
        """Queue ``item`` for the child (feedback is dropped when the queue is full; nothing once it is gone)."""
        if self.lost:
            return
        try:
            self._out.put(item, block=item[0] != "feedback", timeout=1.0)
        except queue.Full:
            pass

    def _send_loop(self) -> None:
        while True:
            item = self._out.get()
            if item is None:
                return
            try:
                self._conn.send(item)
            except (BrokenPipeError, OSError):
                self.lost = True
                return

    def close(self) -> None:
        """Let the queued answers go, close the pipe (the child ends) and wait for it, bounded."""
        try:
            self._out.put(None, timeout=1.0)
            self._sender.join(timeout=1.0)
        except queue.Full:
            pass
        self._conn.close()
        try:
            self._proc.wait(timeout=2.0)
        except subprocess.TimeoutExpired:
            self._proc.terminate()
            self._proc.wait(timeout=2.0)
