"""The demo runner: the sim and the controller as separate ROS 2 processes, recorded.

``ros2 launch`` is not available from PyPI, so this starts the nodes itself
from one scenario, waits for the run to finish, stops them cleanly (SIGINT,
then SIGTERM/SIGKILL after a grace period), and computes the metrics from
what went over the topics. It sets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``
and a private ``ROS_DOMAIN_ID`` when the user has not.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import yaml

from baxter_dac.metrics import RunLog
from baxter_dac.recording.recorder_node import DEFAULT_TOPICS, RecorderNode
from baxter_dac.report import load_run
from baxter_dac.ros.collector import CollectorNode
from baxter_dac.ros.fault_injector import FaultInjector
from baxter_dac.ros.live_view import LiveViewNode
from baxter_dac.ros.trajectory_node import TrajectoryNode
from baxter_dac.runlog import Collected, RunError, log_from_collected
from baxter_dac.scenario import Scenario
from baxter_model.errors import BaxterDacError
from baxter_model.paths import find_config
from baxter_model.ros import topics
from baxter_model.ros.env import PARENT_PID_VAR, localhost_env
from baxter_model.ros.state_publisher import StatePublisherNode

SIM_STOP_TIMEOUT_S = 3.0  # [s] a restarted sim's old process gets SIGKILL after this long
RESTART_REACH_TIMEOUT_S = 10.0  # [s] a restarted sim not enabled after this long is started again
RESTART_ATTEMPTS = 3  # starts of the new sim at most, per sim_restart fault
RUNNER_NICE = 5  # niceness added to this process once the nodes run (recorder and collector off the critical path)

NODES = {
    "sim": "baxter_sim.sim_node",
    "controller": "baxter_dac.ros.controller_node",
}
REALTIME_START_DELAY_S = 1.0  # [s] sim time between the controller being up and the trajectory start


def nest(flat: dict[str, object]) -> dict:
    """Dotted names → nested dicts (the layout of a ROS parameter file)."""
    out: dict = {}
    for name, value in flat.items():
        d = out
        parts = name.split(".")
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = value
    return out


def write_param_file(path: Path, values: dict[str, object]) -> Path:
    """Write ``values`` as a ROS 2 parameter file for every node (``/**``)."""
    def plain(v: object) -> object:
        if isinstance(v, list | tuple | np.ndarray):
            return [plain(x) for x in v]
        if isinstance(v, np.generic):
            return v.item()
        return v

    clean = {k: plain(v) for k, v in values.items()}
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": nest(clean)}}, sort_keys=True))
    return path


#: The reference's ghost robot (recorded runs): frames "reference/...", from /baxter_dac/reference.
#: what draws the arm in a viewer (left out with ``arm=False``)
ARM_TOPICS = (topics.ROBOT_DESCRIPTION, topics.TF, topics.TF_STATIC)
GHOST_PARAMS = {"frame_prefix": "reference/", "joint_states_topic": topics.REFERENCE, "publish_description": False,
                "attach_to": "base", "fill_missing_joints": True}

class Runner:
    """Start, watch and stop the demo's processes.

    Args:
        scenario: the resolved scenario.
        mode: ``lockstep`` or ``realtime``.
        out: output directory (parameter file, node logs, recording).
        record: also start the recorder (``out/run.mcap``).

    """

    def __init__(self, scenario: Scenario, mode: str, out: Path, record: bool = True,
                 faults: list[dict] | None = None, live_view_port: int | None = None, arm: bool = True) -> None:
        """Prepare the run (nothing is started yet).

        Args:
            scenario: what to run.
            mode: ``lockstep`` or ``realtime``.
            out: output directory.
            record: record ``out/run.mcap``.
            faults: ``[{kind, at_s[, duration_s]}]`` to inject.
            live_view_port: serve the topics on a Foxglove WebSocket server on this port (None: no live view).
            arm: publish and record the arm (/robot_description, /tf, /tf_static, the reference ghost) with a
                recording or a live view.

        """
        if mode not in ("lockstep", "realtime"):
            raise BaxterDacError(f"--mode: expected lockstep or realtime, got {mode!r}")
        self.scenario = scenario
        self.mode = mode
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.record = record
        self.live_view_port = live_view_port
        self.arm = arm
        self.live_view = None  # LiveViewNode in this process, with live_view_port
        self.env = localhost_env()
        self.env[PARENT_PID_VAR] = str(os.getpid())  # the nodes end with this process, even on SIGKILL
        self.procs: dict[str, subprocess.Popen] = {}
        self.faults = [dict(f) for f in (faults or [])]
        self.injector = None  # FaultInjector node in this process, when faults are given
        self._retired: list[subprocess.Popen] = []  # processes replaced by a fault (a restarted sim)
        self.traj = scenario.trajectory()
        limit = int(scenario["supervisor.max_trajectory_points"])
        if len(self.traj.times) > limit:
            # The controller would refuse it (logged in its own log) and the run would wait for a motion that
            # never starts: say it here, before anything is started.
            raise BaxterDacError(f"trajectory: {len(self.traj.times)} points, but the controller accepts at most "
                                 f"{limit} (supervisor.max_trajectory_points); resample it or raise the limit")
        self.duration = scenario.duration(self.traj)
        self.t_start = 0.0 if mode == "lockstep" else None
        self._interrupted = False  # a Ctrl-C seen during run(), raised by _spin
        self._callback_faults: set[str] = set()  # kinds of rclpy callback failure reported (see _spin)

    # ----- processes -----
    def _params(self) -> Path:
        values = {k: v for k, v in self.scenario.params.items()}
        values["initial_positions"] = [float(x) for x in self.traj.sample(self.traj.start_time)[0]]
        values["timing_mode"] = self.mode
        values["joint_state_rate_hz"] = min(float(self.scenario["control_rate_hz"]), 1000.0)
        values["trigger"] = "on_state" if self.mode == "lockstep" else "timer"
        if not self.scenario["gravity_compensation"]:
            values["suppress_gravity_compensation"] = True
        if not self.arm:  # the reference JointState only feeds the ghost robot
            values["diagnostics.reference_rate_hz"] = 0.0

        base = self.scenario.path.parent if self.scenario.path else None
        for key in ("trajectory.file", "gains_file"):  # the nodes run elsewhere: absolute paths
            if values.get(key):
                values[key] = str(find_config(str(values[key]), base).resolve())
        self._values = values
        return write_param_file(self.out / "params.yaml", values)

    def _start(self, name: str, extra: list[str] | None = None, sim_time: bool = True,
               log_name: str | None = None) -> None:
        cmd = [sys.executable, "-m", NODES[name], "--ros-args", "--params-file", str(self.param_file)]
        if sim_time:
            cmd += ["-p", "use_sim_time:=true"]
        cmd += extra or []
        logf = open(self.out / f"{log_name or name}.log", "w")  # noqa: SIM115 - closed in stop()
        self.procs[name] = subprocess.Popen(
            cmd, env=self.env, stdout=logf, stderr=subprocess.STDOUT, start_new_session=True
        )
        self.procs[name]._logf = logf  # type: ignore[attr-defined]

    def _check_alive(self) -> None:
        for name, p in self.procs.items():
            if p.poll() is not None:
                tail = (self.out / f"{name}.log").read_text()[-1500:]
                raise RunError(f"node '{name}' exited with code {p.returncode}:\n{tail}")

    def stop(self) -> None:
        """Stop every process: SIGINT, then SIGTERM after 5 s, SIGKILL after 3 more."""
        for f in self.faults:  # never leave a stopped controller behind
            if f["kind"] == "stall" and f.get("started") and not f.get("ended") and "controller" in self.procs:
                os.kill(self.procs["controller"].pid, signal.SIGCONT)
                f["ended"] = time.time_ns()
        for sig, wait in ((signal.SIGINT, 5.0), (signal.SIGTERM, 3.0), (signal.SIGKILL, 2.0)):
            alive = [p for p in self.procs.values() if p.poll() is None]
            if not alive:
                break
            for p in alive:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait
            for p in alive:
                try:
                    p.wait(max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        for p in self.procs.values():
            p._logf.close()  # type: ignore[attr-defined]
        for p in self._retired:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5)
            p._logf.close()  # type: ignore[attr-defined]
        self._retired = []

    # ----- the run -----
    def run(self, timeout_s: float | None = None, progress: bool = True) -> Collected:
        """Run the scenario to its end; return what was collected. Always stops the processes."""
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        self.param_file = self._params()
        timeout_s = timeout_s or (60.0 + 20.0 * self.duration)
        previous = None
        if threading.current_thread() is threading.main_thread():
            # Ctrl-C as a flag, raised as KeyboardInterrupt between executor calls (self._spin): Python's default
            # handler raises inside whatever runs, and inside rclpy's take_message it surfaced as "RuntimeError:
            # Unable to convert call argument '0'" with a traceback (a CI run).
            previous = signal.signal(signal.SIGINT, lambda *_: setattr(self, "_interrupted", True))
        os.environ.update({k: self.env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID",
                                                    "AMENT_PREFIX_PATH")})
        ctx = rclpy.Context()
        rclpy.init(context=ctx, args=[], signal_handler_options=SignalHandlerOptions.NO)
        ex = SingleThreadedExecutor(context=ctx)
        recorder = traj_node = node = None
        self.recorder_summary = ""
        self.recorder_lost: dict[str, int] = {}
        try:
            if self.record:
                # In this process: one DDS participant fewer. With LOCALHOST discovery and no multicast
                # on the loopback, Fast DDS reaches participants 0-3 through its initial peers; a fifth
                # process was seen to stay undiscovered by some of the others.
                rec = {"output": str(self.out / "run.mcap"), "scenario_file": str(self.param_file)}
                if not self.arm:
                    rec["topics"] = sorted(t for t in DEFAULT_TOPICS if t not in (*ARM_TOPICS, topics.REFERENCE))
                recorder = RecorderNode(ctx, rec)
                ex.add_node(recorder)
            # With a recording, the metrics come from the file and the run's fast streams are subscribed to once,
            # by the recorder: the collector follows the run from the recorder's newest messages.
            node = CollectorNode(ctx, full=recorder is None,
                                 latest=recorder.latest.get if recorder is not None else None)
            self._collector = node
            ex.add_node(node)
            if self.live_view_port is not None:
                self.live_view = LiveViewNode(ctx, {"port": int(self.live_view_port)})
                ex.add_node(self.live_view)
            if self.arm and (self.record or self.live_view is not None):
                # the measured robot's /robot_description and /tf, as the bridge's robot_state_publisher gives them
                ex.add_node(StatePublisherNode(ctx, {}, name="baxter_dac_state_publisher"))
                # the reference pose as a ghost robot: the same description under frames "reference/...",
                # attached where the robot stands (Foxglove's URDF layer and RViz's RobotModel take a prefix)
                ex.add_node(StatePublisherNode(ctx, GHOST_PARAMS, name="baxter_dac_reference_state_publisher"))
            if self.faults:
                self.injector = FaultInjector(ctx)
                ex.add_node(self.injector)
            self._start("sim", sim_time=False)
            self._start("controller")
            # In real time the sim ↔ controller exchange is the critical path; the recorder and the collector in
            # this process only listen: let the scheduler serve the nodes first (children keep their priority).
            # Not in lockstep: nothing there waits on the wall clock, and a starved recorder falls behind a run
            # that goes several times faster than real time.
            if self.mode == "realtime":
                try:
                    os.nice(RUNNER_NICE)
                except OSError:
                    pass
            # Discovery can lag by seconds: start the trajectory (and so the motion) only once this process
            # is matched to every stream of the sim and the controller, so the record is complete from t = 0.
            streams = [topics.JOINT_STATES, topics.TRUE_JOINT_STATES, topics.CLOCK, topics.JOINT_COMMAND,
                       topics.CONTROL_STEP]

            def ready() -> bool:
                listener = recorder if recorder is not None else node
                return node.clock is not None and listener.matched(streams)

            self._wait(ex, ready, 60.0, "the sim and the controller to come up and be discovered")
            # The simulated robot starts disabled, as the real one: the demo enables it (and again after a restart).
            from std_msgs.msg import Bool

            self._enable_pub = node.create_publisher(Bool, topics.ENABLE, 10)
            self._enable(ex, node)

            # Published from this process, after the gate above: the recorder takes it at once (same
            # participant), and in lockstep nothing moves before the controller has it.
            p = self.scenario.params
            traj_node = TrajectoryNode(ctx, {
                "trajectory.file": self._values["trajectory.file"],
                "trajectory.motion": str(p["trajectory.motion"]),
                "trajectory.amplitude": float(p["trajectory.amplitude"]),
                "trajectory.time_scale": float(p["trajectory.time_scale"]),
                "start_delay_s": REALTIME_START_DELAY_S if self.mode == "realtime" else 0.0,
                "use_sim_time": True,
            })
            ex.add_node(traj_node)
            self._wait(ex, lambda: node.trajectory_stamp is not None, 60.0, "the trajectory to be published")
            self.t_start = node.trajectory_stamp
            end = self.duration - 1e-9  # [s] trajectory time (the controller's; it survives a sim restart)
            last_print = 0.0
            deadline = time.monotonic() + timeout_s
            while node.progress_s < end:
                self._spin(ex, 0.05)
                self._inject(node.progress_s)
                self._check_alive()
                if time.monotonic() > deadline:
                    raise RunError(f"the run did not reach t={self.duration:.2f} s within {timeout_s:.0f} s "
                                   f"(last answered sample t={node.progress_s:.3f} s; the controller's supervisor: "
                                   f"{node.supervisor or 'nothing heard'})")
                if progress and time.monotonic() - last_print > 1.0:
                    t = max(0.0, node.progress_s)
                    print(f"\r  {self.mode}: t = {t:5.2f} / {self.duration:.2f} s", end="", flush=True)
                    last_print = time.monotonic()
            self._drain_collector(ex, node, node.last_stamp)
            if recorder is not None:
                self._drain_recorder(ex, recorder)
            if progress:
                print(f"\r  {self.mode}: t = {self.duration:5.2f} / {self.duration:.2f} s — done")
            return node.data
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
            self.stop()
            if recorder is not None:
                for _ in range(50):  # take what the nodes sent before they stopped
                    ex.spin_once(timeout_sec=0.01)
                self.recorder_summary = recorder.close()
                self.recorder_lost = recorder.lost_by_topic()
                recorder.destroy_node()
            if traj_node is not None:
                traj_node.destroy_node()
            if self.live_view is not None:
                self.live_view.close()
                self.live_view.destroy_node()
            if self.injector is not None:
                self.injector.join()
                self.injector.destroy_node()
            ex.shutdown()
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown(context=ctx)

    def _spin(self, ex, timeout_s: float) -> None:  # noqa: ANN001
        """One executor wake, then a deferred Ctrl-C (see :meth:`run`) as KeyboardInterrupt.

        A callback of rclpy's own that raises on a message it took (a negative /clock in a time source)
        drops that message; the run goes on, and each kind is reported once.
        """
        try:
            ex.spin_once(timeout_sec=timeout_s)
        except KeyboardInterrupt:
            raise
        except Exception as exc:  # noqa: BLE001 - see the docstring
            key = f"{type(exc).__name__}: {exc}"
            if key not in self._callback_faults:
                self._callback_faults.add(key)
                print(f"\nrunner: a message was dropped: an rclpy callback raised {key}", file=sys.stderr, flush=True)
        if self._interrupted:
            self._interrupted = False
            raise KeyboardInterrupt

    def _enable(self, ex, node) -> None:  # noqa: ANN001
        """Request enable until the sim's /robot/state says enabled."""
        from std_msgs.msg import Bool

        deadline = time.monotonic() + 30.0
        while not node.robot_enabled:
            self._enable_pub.publish(Bool(data=True))
            for _ in range(5):
                self._spin(ex, 0.02)
            self._check_alive()
            if time.monotonic() > deadline:
                raise RunError("the simulated robot did not report enabled within 30 s")

    # ----- fault injection (tests and benchmarks/fault_matrix.py) -----
    def _inject(self, progress_s: float) -> None:
        """Start each due fault of ``self.faults`` once; finish running ones (stall: SIGCONT after its time)."""
        for f in self.faults:
            if f.get("started") is None and progress_s >= f["at_s"] and self.injector.matched(2 + self.record):
                f["started"] = time.time_ns()
                kind = f["kind"]
                if kind == "stall":
                    os.kill(self.procs["controller"].pid, signal.SIGSTOP)
                elif kind == "sim_restart":
                    old = self.procs.pop("sim")
                    os.killpg(old.pid, signal.SIGTERM)  # not waited for here: the recorder keeps spinning
                    self._retired.append(old)
                    f["old"], f["kill_at"] = old, time.monotonic() + SIM_STOP_TIMEOUT_S
                elif kind == "future_stamp":
                    if not self.injector.future_stamp(float(f.get("offset_s", 1e5))):
                        f["started"] = None  # no state seen yet: try again next period
                elif kind == "negative_clock":
                    if not self.injector.negative_clock(int(f.get("sec", -5))):
                        f["started"] = None  # its writers have not matched the readers yet: next period
                elif kind == "flood":
                    self.injector.start_flood(float(f.get("duration_s", 4.0)), float(f.get("rate_hz", 5000.0)))
                else:
                    raise RunError(f"unknown fault kind {kind!r}")
            old = f.get("old")
            if old is not None and (old.poll() is not None or time.monotonic() > f["kill_at"]):
                # The new sim starts once the old one is gone, as after a real restart, and so takes the
                # old one's DDS participant id: with LOCALHOST discovery only ids 0-3 are reached by unicast,
                # and a new sim that came up beside the dying one (id 4 on a busy domain) never saw the
                # runner's enable requests (a CI run waited 240 s).
                if old.poll() is None:
                    os.killpg(old.pid, signal.SIGKILL)
                    old.wait(5)
                f["old"] = None
                f["attempt"] = f.get("attempt", 0) + 1
                self._start("sim", sim_time=False, log_name="sim_restarted" + (
                    f"_{f['attempt']}" if f["attempt"] > 1 else ""))
                self._collector.robot_enabled = False
                f["reenable"], f["restarted_at"] = True, time.monotonic()
            if f.get("reenable"):  # the restarted sim starts disabled: the demo enables it again
                if self._collector.robot_enabled:
                    f["reenable"] = False
                elif (time.monotonic() - f["restarted_at"] > RESTART_REACH_TIMEOUT_S
                      and f["attempt"] < RESTART_ATTEMPTS):
                    # Neither the enable request nor the enabled state got through: DDS did not match this
                    # process with the new sim (seen once in CI: 240 s without). Start it again, as a launch
                    # file's respawn would.
                    print(f"runner: the restarted sim did not become reachable within {RESTART_REACH_TIMEOUT_S:g} s; "
                          "starting it again", file=sys.stderr, flush=True)
                    old = self.procs.pop("sim")
                    os.killpg(old.pid, signal.SIGTERM)
                    self._retired.append(old)
                    f["old"], f["kill_at"], f["reenable"] = old, time.monotonic() + SIM_STOP_TIMEOUT_S, False
                elif time.time_ns() - f.get("last_enable", 0) > 0.1e9:
                    from std_msgs.msg import Bool

                    self._enable_pub.publish(Bool(data=True))
                    f["last_enable"] = time.time_ns()
            if (f["kind"] == "future_stamp" and f.get("started") and f.get("sent", 1) < int(f.get("repeat", 1))
                    and time.time_ns() - f["started"] >= 0.02e9 * f.get("sent", 1)):
                if self.injector.future_stamp(float(f.get("offset_s", 1e5))):
                    f["sent"] = f.get("sent", 1) + 1
            if (f["kind"] == "stall" and f.get("started") and not f.get("ended")
                    and time.time_ns() - f["started"] >= f.get("duration_s", 0.5) * 1e9):
                os.kill(self.procs["controller"].pid, signal.SIGCONT)
                f["ended"] = time.time_ns()

    def _drain_collector(self, ex, node, stamp: float, timeout_s: float = 10.0) -> None:  # noqa: ANN001
        """Spin until the collector has heard every stream up to ``stamp`` [s] (its final reference).

        One ``spin_once`` takes one message; a fixed number of them left a lagging stream's tail unheard.
        Gives up after ``timeout_s`` or when nothing arrives for 0.5 s (a stream the run does not have).
        """
        deadline = time.monotonic() + timeout_s
        count, idle_since = -1, time.monotonic()
        while time.monotonic() < deadline and not node.caught_up(stamp):
            n = sum(len(d) for d in (node.data.reference, node.data.error, node.data.truth, node.data.state))
            if n != count:
                count, idle_since = n, time.monotonic()
            elif time.monotonic() - idle_since > 0.5:
                return
            self._spin(ex, 0.01)

    def _drain_recorder(self, ex, recorder, timeout_s: float = 10.0) -> None:  # noqa: ANN001
        """Spin until the recorder has caught up with the nodes on every topic, before they are stopped.

        A stopped writer's unacknowledged samples are gone, and a loaded host had left the last 0.5 s of a run
        unrecorded. Each subscription is its own queue, so this is judged per topic: caught up when the last
        message handled on it came off the wire < 50 ms ago, or nothing new was handled on it for 0.2 s (a
        topic at a low rate, or lockstep at its end).
        """
        deadline = time.monotonic() + timeout_s
        counts: dict[str, int] = {}
        changed: dict[str, float] = {}
        while time.monotonic() < deadline:
            now_ns, now = time.time_ns(), time.monotonic()
            behind = False
            for topic, n in recorder.received.items():
                if counts.get(topic) != n:
                    counts[topic], changed[topic] = n, now
                fresh = now_ns - recorder.last_received_by_topic.get(topic, 0) < 50_000_000
                if not fresh and now - changed[topic] <= 0.2:
                    behind = True
            if not behind and counts:
                return
            self._spin(ex, 0.01)

    def _wait(self, ex, cond, timeout: float, what: str) -> None:  # noqa: ANN001
        deadline = time.monotonic() + timeout
        while not cond():
            self._spin(ex, 0.05)
            self._check_alive()
            if time.monotonic() > deadline:
                raise RunError(f"timed out after {timeout:.0f} s waiting for {what}")


def run_demo(scenario: Scenario, mode: str, out: Path, record: bool = True,
             live_view_port: int | None = None, arm: bool = True) -> tuple[RunLog, Collected]:
    """Run the demo and return the log (as the offline simulation's) and the raw collection."""
    runner = Runner(scenario, mode, out, record=record, live_view_port=live_view_port, arm=arm)
    data = runner.run()
    data.recorder_summary = runner.recorder_summary
    data.recorder_lost = runner.recorder_lost
    rec = Path(out) / "run.mcap"
    if record and rec.exists():
        log, _ = load_run(rec)  # the recording is the record of the run: report gives the same numbers
        return log, data
    limits = np.asarray(scenario["controller.torque_limits"])
    return log_from_collected(data, runner.t_start, limits, runner.duration), data

