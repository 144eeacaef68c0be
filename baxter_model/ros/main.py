"""The one ``main`` shape of every node: init, build (typed errors → exit 2), spin until a signal, clean up.

SIGINT and SIGTERM only set a flag; the spin loop (``spin_once`` with a timeout, so a node whose
timers never fire — a missing ``/clock`` — still stops) ends, ``on_exit`` runs with the context
still valid (a last command can be sent), then the node and the context are shut down. So a
stop ends with rc 0 and no traceback, never in the middle of a callback.
"""

from __future__ import annotations

import gc
import signal
import sys
from collections.abc import Callable

from baxter_model.errors import BaxterDacError
from baxter_model.ros.env import die_with_parent

SPIN_TIMEOUT_S = 0.05  # [s] longest wait of the spin loop: how fast a stop request is seen


def run_node(label: str, factory: Callable[[], object], args: list[str] | None = None,
             on_exit: Callable[[object], None] | None = None) -> int:
    """Run the node made by ``factory`` until SIGINT / SIGTERM / shutdown.

    Args:
        label: name used in the error message (``"sim: error: ..."``).
        factory: builds the node (after ``rclpy.init``).
        args: command line (default ``sys.argv``), for ``--ros-args``.
        on_exit: called with the node before it is destroyed (last command, closing files).

    Returns:
        0 after a normal stop, 2 when the node could not be built (reason on stderr).

    """
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    # A plain flag, no lock: a handler that takes a lock (threading.Event.set) deadlocks when a second signal
    # interrupts the first handler while it holds it (seen: SIGTERM from PR_SET_PDEATHSIG and from the runner).
    stop = [False]

    def request_stop(*_: object) -> None:
        stop[0] = True

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, request_stop)
    die_with_parent()
    try:
        rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: BLE001 - rclpy's RCLError: e.g. a --params-file rcl cannot parse
        print(f"{label}: error: {exc}", file=sys.stderr)
        return 2
    try:
        node = factory()
    except (BaxterDacError, OSError) as exc:
        print(f"{label}: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    # Everything built so far (modules, models, the node) lives as long as the process: moved out of the
    # collector's generations, so a full collection no longer walks it and stalls the control loop.
    gc.collect()
    gc.freeze()
    reported: set[str] = set()
    try:
        while not stop[0] and rclpy.ok():
            try:
                executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
            except (KeyboardInterrupt, ExternalShutdownException):
                raise
            except Exception as exc:  # noqa: BLE001 - a callback of rclpy's own raised on a message it took
                # The node's own callbacks catch what they reject; this is the net under rclpy's (time
                # source, parameter and action services). The message is dropped, the node goes on; each
                # kind of failure is reported once, and a node that holds state is told (it may hold the arm).
                key = f"{type(exc).__name__}: {exc}"
                if key not in reported and len(reported) < 100:
                    reported.add(key)
                    print(f"{label}: a message was dropped: an rclpy callback raised {key}", file=sys.stderr,
                          flush=True)
                on_fault = getattr(node, "on_callback_fault", None)
                if on_fault is not None:
                    on_fault(key)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if on_exit is not None:
            try:
                on_exit(node)
            except Exception as exc:  # noqa: BLE001 - a failing goodbye must not turn a clean stop into a crash
                print(f"{label}: while stopping: {exc}", file=sys.stderr)
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
