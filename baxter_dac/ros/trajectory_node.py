"""The ``trajectory`` node: publishes one reference (latched) on the trajectory topic.

The default pick-and-place or a JointTrajectory-shaped YAML file
(``trajectory.file``), optionally scaled; header stamp ``start_time_s``
(0 = the controller starts it on receipt). Transient-local QoS, so a
controller started later still receives it; the node stays up until Ctrl-C.
"""

from __future__ import annotations

import sys

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from trajectory_msgs.msg import JointTrajectory as JointTrajectoryMsg

from baxter_dac import params as P
from baxter_dac.ros.clock_guard import guard_time_source
from baxter_dac.ros.convert import trajectory_to_msg
from baxter_dac.scenario import Scenario
from baxter_model.ros import topics
from baxter_model.ros.main import run_node
from baxter_model.ros.params import declare

_SPECS = [P.ALL_PARAMS[n] for n in ("trajectory.file", "trajectory.motion", "trajectory.amplitude",
                                          "trajectory.time_scale")] + [
    P.ParamSpec("start_time_s", "float", 0.0, "s", "header stamp: when t = 0 of the trajectory is (0 = on receipt)",
                0.0, None),
    P.ParamSpec("start_delay_s", "float", 0.0, "s",
                "if > 0: stamp = this node's clock at publication + delay (overrides start_time_s)", 0.0, 3600.0),
]


class TrajectoryNode(Node):
    """Publishes the configured trajectory once, latched."""

    def __init__(self, context: object = None, overrides: dict[str, object] | None = None) -> None:
        """Load the trajectory (errors name the field) and publish it.

        Args:
            context: rclpy context (None: the default one).
            overrides: parameter values for an in-process publisher, name -> value.

        """
        from rclpy.parameter import Parameter

        params = [Parameter(k, value=v) for k, v in (overrides or {}).items()]
        super().__init__("baxter_dac_trajectory", context=context, parameter_overrides=params)
        values = declare(self, _SPECS)
        guard_time_source(self, lambda j: self.get_logger().warning(j.text, throttle_duration_sec=1.0))
        scen = Scenario.from_params({k: v for k, v in values.items() if k in P.ALL_PARAMS})
        self.traj = scen.trajectory()
        self.pub = self.create_publisher(JointTrajectoryMsg, topics.TRAJECTORY, topics.LATCHED_QOS)
        self.values = values
        self.src = values["trajectory.file"] or f"motion {values['trajectory.motion']}"
        if values["start_delay_s"] > 0:
            self._poll = self.create_timer(0.01, self._publish_when_clock)  # with use_sim_time: wait for /clock
        else:
            self._publish(float(values["start_time_s"]))

    def _publish_when_clock(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        if now <= 0.0:
            return
        self._poll.cancel()
        self._publish(now + float(self.values["start_delay_s"]))

    def _publish(self, start: float) -> None:
        self.msg = trajectory_to_msg(self.traj, start)
        self.pub.publish(self.msg)
        # Re-sent (identical, so a controller ignores the repeat) when a new subscriber has matched since the
        # last check, for listeners whose late-joiner delivery of the latched sample did not happen (seen with
        # raw subscriptions). Not periodically: a periodic re-send overrode a trajectory another node had sent
        # since. Steady clock: with use_sim_time a timer fired on every /clock step of a lockstep run.
        self._subscribers = self.pub.get_subscription_count()
        self._repeat = self.create_timer(0.5, self._resend_to_new_subscribers,
                                         clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"published {self.src} ({len(self.traj.times)} points, {self.traj.duration:.2f} s) on "
            f"{topics.TRAJECTORY}, start {'on receipt' if start == 0 else f't={start:.3f} s'}")

    def _resend_to_new_subscribers(self) -> None:
        n = self.pub.get_subscription_count()
        if n > self._subscribers:
            self.pub.publish(self.msg)
        self._subscribers = n


def main(args: list[str] | None = None) -> int:
    """Run the trajectory publisher until Ctrl-C."""
    return run_node("trajectory", TrajectoryNode, args)


if __name__ == "__main__":
    sys.exit(main())
