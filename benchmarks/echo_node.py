"""The latency floor of bench_latency.py: an rclpy node that answers each joint state at once, no control law.

Same shape as the controller node's state → command path, minus the loop core and the law: the package's
``run_node`` spin loop (SingleThreadedExecutor), the controller's QoS under ``trigger: on_state``, the
state converted by ``arm_state``, one JointCommand on the command topic and one ControlStep on
/baxter_dac/control_step whose header.stamp is the answered state's (as the controller node does, for
pairing).
Run: .venv/bin/python benchmarks/echo_node.py (bench_latency.py starts it)
"""

from __future__ import annotations

import sys

from baxter_core_msgs.msg import JointCommand
from baxter_dac_msgs.msg import ControlStep
from rclpy.node import Node
from sensor_msgs.msg import JointState

from baxter_dac.ros.convert import arm_state
from baxter_model.errors import BaxterDacError
from baxter_model.joints import JOINT_NAMES
from baxter_model.ros import topics
from baxter_model.ros.main import run_node


class EchoNode(Node):
    """Answers every joint state with a command and a stamped echo."""

    def __init__(self) -> None:
        """Create the subscription and the two publishers."""
        super().__init__("bench_echo")
        self.cmd_pub = self.create_publisher(JointCommand, topics.JOINT_COMMAND, topics.STREAM_QOS)
        self.err_pub = self.create_publisher(ControlStep, topics.CONTROL_STEP, topics.STREAM_QOS)
        # The controller node's state QoS under trigger on_state (every state answered; a backlog of 2 at most).
        self.create_subscription(JointState, topics.JOINT_STATES, self._on_state, topics.ON_STATE_QOS)
        self._cache: dict = {}
        self.answered = 0

    def _on_state(self, msg: JointState) -> None:
        try:
            q, qd = arm_state(msg, self._cache)
        except BaxterDacError:
            return
        cmd = JointCommand()
        cmd.mode = JointCommand.TORQUE_MODE
        cmd.names = list(JOINT_NAMES)
        cmd.command = [float(x) for x in q]
        self.cmd_pub.publish(cmd)
        err = ControlStep(name=list(JOINT_NAMES), position_error=q.tolist(), velocity_error=qd.tolist(),
                          command=cmd.command)
        err.header.stamp = msg.header.stamp
        self.err_pub.publish(err)
        self.answered += 1


def main(args: list[str] | None = None) -> int:
    """Run the echo node until SIGINT/SIGTERM."""
    return run_node("echo", EchoNode, args,
                    on_exit=lambda n: print(f"echo: answered {n.answered} states", flush=True))


if __name__ == "__main__":
    sys.exit(main())
