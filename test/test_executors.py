"""Bench executors (baxter_dac.executors): the local pool and a real dask.distributed cluster agree."""

from __future__ import annotations

import json

import pytest

from baxter_dac.bench import run_matrix, write_reports
from baxter_dac.executors import map_tasks
from baxter_model.errors import ConfigError

#: Fields of a cell that are measured times, not results (they differ from run to run).
TIMES = ("step_us_median", "step_us_p99")


def _numbers(cells: list[dict]) -> list[tuple]:
    out = []
    for c in cells:
        s = {k: v for k, v in c["summary"].items() if k not in TIMES}
        m = {k: v for k, v in c["metrics"].items() if k != "controller_step_us"}
        out.append((c["scenario"], c["controller"], json.dumps(s, sort_keys=True), json.dumps(m, sort_keys=True)))
    return out


def _short(tmp_path, name: str, extra: str = "") -> str:  # noqa: ANN001
    f = tmp_path / f"{name}.yaml"
    f.write_text(f"/**:\n  ros__parameters:\n    scenario:\n      name: {name}\n    duration_s: 2.0\n{extra}")
    return str(f)


def test_local_pool_and_dask_cluster_give_the_same_bench_numbers(tmp_path) -> None:  # noqa: ANN001
    """Bench cells on a 2-worker LocalCluster (processes, loopback only) equal those of the local pool, bit for bit."""
    distributed = pytest.importorskip("distributed")
    scen = [_short(tmp_path, "s_nominal"), _short(tmp_path, "s_payload", "    payload:\n      mass_kg: 1.0\n")]
    kinds = ["dac", "pid"]
    local = run_matrix(kinds, scen, jobs=2, progress=False, timing_rounds=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, worker_dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        remote = run_matrix(kinds, scen, progress=False, timing_rounds=1, scheduler=cluster.scheduler_address)
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info(n_workers=-1)["workers"]) == 2
    assert [c["error"] for c in remote] == [None] * 4
    assert _numbers(local) == _numbers(remote)
    a, _ = write_reports(local, tmp_path / "local")
    b, _ = write_reports(remote, tmp_path / "dask")
    cells_a = json.loads(a.read_text())["cells"]
    cells_b = json.loads(b.read_text())["cells"]
    assert _numbers(cells_a) == _numbers(cells_b)


def test_map_tasks_keeps_task_order_and_checks_arguments() -> None:
    """map_tasks returns results in task order (pool of 2) and rejects jobs < 1 and an address without a scheme."""
    assert map_tasks(pow, [(2, k) for k in range(6)], jobs=2) == [2**k for k in range(6)]
    with pytest.raises(ConfigError, match="jobs"):
        map_tasks(pow, [(2, 1)], jobs=0)
    with pytest.raises(ConfigError, match="tcp://"):
        map_tasks(pow, [(2, 1)], scheduler="localhost:8786")
