"""Publish a recording back onto its topics with the original timing (``ros2 bag play`` for machines without it).

Safe by default: the robot's command topics (:data:`COMMAND_TOPICS`: joint command, gravity-compensation
suppression, command timeout) are not published unless ``include_commands`` is set, since with the Baxter
bridge up they would drive the real arm open-loop. DDS: the user's ``ROS_DOMAIN_ID`` (unset: the ROS
default, 0), so RViz and Foxglove on that domain see the replay; discovery stays on this host unless
``ROS_AUTOMATIC_DISCOVERY_RANGE`` says otherwise. Both are printed.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path

from baxter_dac.recording.mcap_io import read_run, topic_info
from baxter_dac.recording.recorder_node import message_class
from baxter_dac.recording.schema import replay_qos_profile
from baxter_model.errors import BaxterDacError
from baxter_model.ros import topics as T

#: Topics that move the robot: never replayed unless asked for.
COMMAND_TOPICS = (T.JOINT_COMMAND, T.SUPPRESS_GRAVITY, T.COMMAND_TIMEOUT)
#: [s] --wait-for-subscribers: how long to wait after every publisher sees a subscriber. Discovery is one way
#: at a time: a reader the writer has matched may not have matched the writer yet, and a volatile reader gets
#: only what is sent after it has. 0.2 s had lost the first 20 of 30 messages on a loaded CI host (twice);
#: a deeper writer history did not help (10 of 30).
DISCOVERY_SETTLE_S = 1.0


def replay(path: str | Path, rate: float = 1.0, topics: Sequence[str] | None = None, loop: bool = False,
           start_offset: float = 0.0, context: object = None, max_loops: int | None = None,
           wait_for_subscribers: bool = False, wait_timeout_s: float = 10.0, include_commands: bool = False) -> int:
    """Play ``path``: each message at its log time / ``rate``, serialized bytes as recorded.

    Timing follows the log (receive) time, as ``ros2 bag play`` does: a lockstep recording,
    made faster than real time, plays at the speed it was recorded. ``/clock`` comes from the
    recording's own ``/clock`` messages (play them for nodes with ``use_sim_time``); only a
    recording without ``/clock`` gets one made from its log time. QoS per topic is
    adapted from the recorded ``offered_qos_profiles`` (as rosbag2 does). Command topics are
    left out unless ``include_commands``; topics whose type is not installed are skipped with a warning.

    Raises:
        BaxterDacError: bad rate or start offset, unknown topics, a command topic asked for without
            ``include_commands``, or nothing to play (e.g. a start offset beyond the end).

    Returns:
        0 when done (or interrupted).

    """
    import math
    import os
    import signal
    import threading

    import rclpy
    from rclpy.duration import Duration
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock

    if not (rate > 0 and math.isfinite(rate)):
        raise BaxterDacError(f"--rate: expected a finite number > 0, got {rate}")
    if not (start_offset >= 0 and math.isfinite(start_offset)):
        raise BaxterDacError(f"--start-offset: expected a finite number >= 0 [s], got {start_offset}")
    path = Path(path)
    info = topic_info(path)
    chosen = list(info) if not topics else list(topics)
    unknown = [t for t in chosen if t not in info]
    if unknown:
        raise BaxterDacError(f"--topics: not in the recording: {unknown} (it has {sorted(info)})")
    commands = [t for t in chosen if t in COMMAND_TOPICS]
    if commands and include_commands:
        print(f"replay: WARNING: publishing the command topics {commands}: with a robot (or the Baxter bridge) "
              "on this domain, the recorded commands drive it open-loop", file=sys.stderr, flush=True)
    elif commands and topics:
        raise BaxterDacError(f"--topics: {commands} command the robot; add --include-commands to replay them")
    elif commands:
        chosen = [t for t in chosen if t not in COMMAND_TOPICS]
        print(f"replay: not publishing the command topics {commands} (--include-commands to replay them)",
              flush=True)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    classes = {}
    for t in chosen:
        try:
            classes[t] = message_class(info[t]["type"])
        except (ImportError, AttributeError, TypeError, ValueError) as err:
            print(f"replay: WARNING: skipping {t}: type {info[t]['type']!r} is not installed ({err})",
                  file=sys.stderr, flush=True)
    chosen = list(classes)
    domain = os.environ.get("ROS_DOMAIN_ID", "")
    print(f"replay: {len(chosen)} topics of {path} on ROS_DOMAIN_ID={domain or '0 (unset: the ROS default)'}, "
          f"discovery {os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']}", flush=True)
    own_ctx = context is None
    if own_ctx:
        context = rclpy.Context()
        rclpy.init(context=context, args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("baxter_dac_replay", context=context)
    pubs = {}
    for t in chosen:
        qos = replay_qos_profile(info[t]["qos"])
        pubs[t] = node.create_publisher(classes[t], t, qos)
    # A recording with its own /clock (sim time) keeps it; a clock made from the receive time would
    # contradict the messages' sim-time stamps. Only a recording without /clock gets one from its log time.
    own_clock = "/clock" not in info
    if "/clock" in info and "/clock" not in chosen:
        node.get_logger().warning("/clock is in the recording but not played: nodes with use_sim_time will not "
                                  "follow the replay (add /clock to --topics)")
    clock_pub = node.create_publisher(Clock, "/clock", 10) if own_clock else None
    deadline = time.monotonic() + (wait_timeout_s if wait_for_subscribers else 0.5)
    while time.monotonic() < deadline:
        if wait_for_subscribers and all(p.get_subscription_count() > 0 for p in pubs.values()):
            time.sleep(DISCOVERY_SETTLE_S)  # the matched readers also learn of the writers
            break
        time.sleep(0.05)
    if wait_for_subscribers:
        missing = [t for t, p in pubs.items() if p.get_subscription_count() == 0]
        if missing:
            node.get_logger().warning(f"no subscriber after {wait_timeout_s:g} s on {missing}; playing anyway")
    loops = 0
    stop = [False]
    previous = None
    if threading.current_thread() is threading.main_thread():
        # Ctrl-C as a flag, checked between messages: the default handler raises inside whatever runs, and
        # inside rclpy's C++ calls that ends in a RuntimeError traceback instead of a clean stop.
        previous = signal.signal(signal.SIGINT, lambda *_: stop.__setitem__(0, True))
    try:
        while not stop[0]:
            t0_log = None
            played = 0
            t0_wall = time.monotonic()
            for msg in read_run(path, chosen):
                if stop[0]:
                    break
                if t0_log is None:
                    t0_log = msg.log_time_ns + int(start_offset * 1e9)
                if start_offset > 0 and msg.log_time_ns < t0_log:
                    continue  # before the requested start (receive times are not sorted: no skip without offset)
                due = t0_wall + (msg.log_time_ns - t0_log) * 1e-9 / rate
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                if clock_pub is not None:
                    ns = msg.log_time_ns
                    c = Clock()
                    c.clock.sec, c.clock.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
                    clock_pub.publish(c)
                pubs[msg.topic].publish(msg.data)
                played += 1
            if stop[0]:
                break
            if played == 0:
                # Looping would re-read the file at full speed forever, logging this each time.
                raise BaxterDacError(f"nothing to play in {path} (--start-offset {start_offset:g} s, topics {chosen})")
            loops += 1
            if not loop or (max_loops is not None and loops >= max_loops):
                break
    except KeyboardInterrupt:
        pass
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
        for pub in pubs.values():  # reliable samples still in flight would be lost with the writer (seen under load)
            pub.wait_for_all_acked(Duration(seconds=1.0))
        node.destroy_node()
        if own_ctx:
            rclpy.try_shutdown(context=context)
    return 0


if __name__ == "__main__":
    sys.exit(replay(sys.argv[1]))
