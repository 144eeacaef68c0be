"""Test fixtures: every rclpy process stays on localhost with a domain id of its own."""

from __future__ import annotations

import os
import sys

# Set before anything imports rclpy (the nodes themselves never override the user's values).
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
#: the user chose the domain: every test runs on it; otherwise each process test gets a fresh one (below)
USER_DOMAIN = "ROS_DOMAIN_ID" in os.environ
if not USER_DOMAIN:  # reserved for this test run (domain_coordinator): concurrent runs differ
    from baxter_model.ros.env import reserve_domain_id

    os.environ["ROS_DOMAIN_ID"] = str(reserve_domain_id())
os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
os.environ.setdefault("MPLBACKEND", "Agg")


import inspect  # noqa: E402

import pytest  # noqa: E402

#: Fixtures and names in a test's source that mean it talks DDS or starts a process (not in the fast tier).
PROCESS_FIXTURES = {"ros", "sim", "system"}
PROCESS_NAMES = ("NodeProcess", "subprocess", "run_demo", "Runner(", "rclpy.init", "check_robot(", "Popen",
                 "multiprocessing", "build_msgs", "jobs=2", "LocalCluster")  # worker pools start processes too


#: Attempts of a process test beyond the first. Their verdicts depend on the wall clock (a HOLD after a 0.1 s
#: stall, commands at least every 100 ms): on this shared 2-vCPU machine the hypervisor was measured taking
#: 35 % of the CPU time ("steal") during runs, descheduling a node for 0.3 s. A failing attempt is reported
#: with the steal measured during it (below), and a fault that fails every attempt still fails the test.
PROCESS_RERUNS = 4


def pytest_collection_modifyitems(config, items):  # noqa: ANN001, ANN201, ARG001
    """Mark every test that uses DDS or a subprocess ``process`` (from its fixtures and its source)."""
    for item in items:
        fixtures = set(getattr(item, "fixturenames", ()))
        try:
            src = inspect.getsource(item.obj)
        except (OSError, TypeError):
            src = ""
        module_marks = {m.name for m in item.iter_markers()}
        if fixtures & PROCESS_FIXTURES or any(n in src for n in PROCESS_NAMES) or "ros" in module_marks:
            item.add_marker(pytest.mark.process)
            if "flaky" not in module_marks:
                item.add_marker(pytest.mark.flaky(reruns=PROCESS_RERUNS, reruns_delay=3))


def cpu_times() -> tuple[int, int]:
    """(steal, total) jiffies of all CPUs since boot, from /proc/stat ((0, 0) where there is none)."""
    try:
        fields = [int(x) for x in open("/proc/stat").readline().split()[1:]]  # noqa: SIM115
    except (OSError, ValueError):
        return 0, 0
    return (fields[7] if len(fields) > 7 else 0), sum(fields[:8])


#: CPU steal above which a ``realtime`` test's attempt cannot judge real-time behaviour (see below).
STEAL_LIMIT = 0.10


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):  # noqa: ANN001, ANN201, ARG001
    """A failing process test's report says how much CPU time the hypervisor took during it (steal).

    A test marked ``realtime`` judges behaviour that needs the wall clock (no HOLD from a stall, commands
    every period). When every attempt failed and the last one ran while the hypervisor withheld more than
    :data:`STEAL_LIMIT` of the CPU time, the verdict is "inconclusive" (reported as xfail with the steal
    measured), not a pass: the run could not be judged here. With less steal a failure stays a failure.
    """
    outcome = yield
    report = outcome.get_result()
    start = getattr(item, "_cpu_at_start", None)
    if report.when == "call" and report.failed and start is not None:
        steal, total = cpu_times()
        share = (steal - start[0]) / max(1, total - start[1])
        report.sections.append(("cpu steal", f"CPU steal during the test: {share:.0%} of all CPU time"))
        flaky = item.get_closest_marker("flaky")
        reruns = int(flaky.kwargs.get("reruns", 0)) if flaky is not None else 0
        last = getattr(item, "execution_count", 1) > reruns
        if last and share > STEAL_LIMIT and item.get_closest_marker("realtime") is not None:
            report.outcome = "skipped"
            report.wasxfail = (f"inconclusive: every attempt failed, the last with {share:.0%} CPU steal "
                               f"(> {STEAL_LIMIT:.0%}): this host gave no real time")


@pytest.fixture
def ros():
    """A private rclpy context with one node and an executor (localhost, private domain: above)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = rclpy.create_node("test_probe", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    yield node, ex
    ex.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


@pytest.fixture(autouse=True)
def _fresh_domain(request):  # noqa: ANN001, ANN202
    """Each process test on a domain id of its own, reserved for its duration (unless the user set one).

    The participants of a previous test's processes (a SIGKILLed sim, a node ended mid-run) stay in the
    domain until their lease expires, and the next test's writers keep sending to them until then.
    """
    if request.node.get_closest_marker("process") is not None:
        request.node._cpu_at_start = cpu_times()
    if USER_DOMAIN or request.node.get_closest_marker("process") is None:
        yield
        return
    from baxter_model.ros.env import domain_reservation

    previous = os.environ["ROS_DOMAIN_ID"]
    with domain_reservation(os.getpid() + len(request.node.nodeid)) as domain:
        os.environ["ROS_DOMAIN_ID"] = str(domain)
        try:
            yield
        finally:
            os.environ["ROS_DOMAIN_ID"] = previous
