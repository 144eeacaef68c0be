"""`baxter-dac tune` (baxter_dac.tune): search spaces, objective, storages, outputs; short studies only."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import optuna
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from baxter_dac import params as P
from baxter_dac.cli import main
from baxter_dac.controllers.dac import TABLE2, DacGains
from baxter_dac.scenario import Scenario
from baxter_dac.tune import (
    DacSpace,
    DacTiedSpace,
    Evaluator,
    PidSpace,
    TdeSpace,
    TuneConfig,
    _objective,
)
from baxter_model.paths import config_dir

BIN = Path(sys.executable).parent


def _short_scenario(tmp: Path, name: str = "short", extra: str = "") -> Path:
    """A 1.8 s training scenario (the wide pick-and-place's start): episodes of ~40 ms."""
    f = tmp / f"{name}.yaml"
    f.write_text(f"""/**:
  ros__parameters:
    scenario:
      name: {name}
    gains_file: dac_table2.yaml
    duration_s: 1.8
{extra}""")
    return f


def test_dac_space_start_point_is_table2_where_groups_agree() -> None:
    """DacTiedSpace (the former space) maps its start point to Table 2 (p2, p3, α2, β2 = 0.1·α2, γ, λ), β1 = 0.1·α1."""
    sp = DacTiedSpace(np.ones(7))
    v = sp.params(sp.start_point())
    for n in ("p2", "p3", "alpha2", "beta2", "gamma1", "lambda1", "gamma2", "lambda2"):
        np.testing.assert_allclose(v[f"dac.{n}"], getattr(TABLE2, n), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(v["dac.beta1"]), 0.1 * np.asarray(v["dac.alpha1"]))
    np.testing.assert_allclose(v["dac.alpha1"][:4], [6000.0] * 4)  # shoulder and elbow groups


def test_dac_margin_rule_is_dacgains_scaled() -> None:
    """DacSpace.scaled(×1.5) equals DacGains.scaled(1.5): every adaptation rate and δ, ρ ×1.5, p2/p3 kept."""
    sp = DacTiedSpace(np.ones(7))
    v = sp.params(sp.start_point())
    strip = {k.removeprefix("dac."): x for k, x in v.items()}
    expected = DacGains.from_mapping(strip).scaled(1.5)
    got = DacGains.from_mapping({k.removeprefix("dac."): x for k, x in sp.scaled(v, 1.5).items()})
    for n in ("p2", "p3", "delta", "rho", "alpha1", "beta1", "lambda2"):
        np.testing.assert_allclose(getattr(got, n), getattr(expected, n))


def test_pid_space_scales_by_inertia() -> None:
    """PidSpace: Kp = ωn²·J, Kd = 2ζωn·J, Ki = Kp/T_i per joint, groups tied."""
    inertia = np.array([1.0, 2.0, 0.1, 0.2, 0.05, 0.06, 0.04])
    sp = PidSpace(inertia)
    x = {**{f"omega_n_{g}": w for g, w in zip(("shoulder", "elbow", "wrist"), (10.0, 20.0, 30.0), strict=True)},
         **{f"zeta_{g}": 1.0 for g in ("shoulder", "elbow", "wrist")},
         **{f"ti_{g}": 0.5 for g in ("shoulder", "elbow", "wrist")}}
    v = sp.params(x)
    w = np.array([10, 10, 20, 20, 30, 30, 30.0])
    np.testing.assert_allclose(v["pid.kp"], w**2 * inertia)
    np.testing.assert_allclose(v["pid.kd"], 2 * w * inertia)
    np.testing.assert_allclose(v["pid.ki"], w**2 * inertia / 0.5)


def test_diverging_trial_is_pruned(tmp_path) -> None:  # noqa: ANN001
    """A TDE point beyond its stability bound (M̄ scale 0.4 > 0.19) diverges and is pruned, not completed."""
    cfg = TuneConfig("tde", [str(_short_scenario(tmp_path))], {"duration_s": 4.0}, 0)
    ev = Evaluator(cfg)
    study = optuna.create_study()
    study.enqueue_trial({**TdeSpace(np.ones(7)).start_point(), "mbar_scale": 0.4,
                         **{f"omega_n_{g}": 40.0 for g in ("shoulder", "elbow", "wrist")}})
    study.enqueue_trial(TdeSpace(np.ones(7)).start_point())
    study.optimize(_objective(ev), n_trials=2)
    bad, good = study.trials
    assert bad.state == optuna.trial.TrialState.PRUNED and bad.user_attrs["pruned_by"] == "divergence"
    assert good.state == optuna.trial.TrialState.COMPLETE and good.value < 3.0
    assert good.user_attrs["constraint_names"] == [c.name for c in ev.checks]
    assert len(good.user_attrs["constraints"]) == len(ev.checks) == 5  # delay, noise, ×1.5, ×0.67, amplitude


def _tune(args: list[str]) -> dict:
    assert main(["tune", "--no-progress", "--no-figures", *args]) == 0
    out = Path(args[args.index("--out") + 1])
    return json.loads((out / "tune.json").read_text())


def test_tune_is_deterministic_for_a_seed_and_writes_its_outputs(tmp_path) -> None:  # noqa: ANN001
    """Two --jobs 1 runs with one seed give the same trials; tune.json has its fields; gains.yaml is a ROS file."""
    scen = str(_short_scenario(tmp_path))
    a = _tune(["--scenarios", scen, "--controller", "pid", "--trials", "4", "--seed", "3",
               "--out", str(tmp_path / "a")])
    b = _tune(["--scenarios", scen, "--controller", "pid", "--trials", "4", "--seed", "3",
               "--out", str(tmp_path / "b")])
    assert a["best_params"] == b["best_params"] and a["best_value"] == b["best_value"]
    assert a["per_scenario"] == b["per_scenario"]
    for key in ("best_value", "per_scenario", "n_trials_total", "search_space", "seed", "storage", "study"):
        assert key in a, key
    assert a["n_trials_total"] == 4 and a["seed"] == 3
    assert a["storage"] == str((tmp_path / "a" / "study.journal").resolve())
    assert set(a["search_space"]) == {f"{n}_{g}" for n in ("omega_n", "zeta", "ti") for g in ("shoulder", "elbow",
                                                                                              "wrist")}
    # resumable: a second run on the same storage adds its trials to the study
    c = _tune(["--scenarios", scen, "--controller", "pid", "--trials", "2", "--seed", "3",
               "--out", str(tmp_path / "a")])
    assert c["n_trials_total"] == 6 and c["n_trials_run"] == 2
    # gains.yaml: a ROS 2 parameter file (rclpy's own parser) and a scenario's gains_file by absolute path
    from rclpy.parameter import parameter_dict_from_yaml_file

    gains = tmp_path / "a" / "gains.yaml"
    ros = parameter_dict_from_yaml_file(str(gains), use_wildcard=True)
    assert {"pid.kp", "pid.ki", "pid.kd"} <= set(ros)
    user = tmp_path / "user.yaml"
    user.write_text(f"/**:\n  ros__parameters:\n    gains_file: {gains}\n    controller:\n      type: pid\n")
    s = Scenario.load(user)
    np.testing.assert_allclose(s["pid.kp"], c["gains"]["pid.kp"], rtol=1e-5)


def test_dac_gains_file_has_the_keys_of_table2(tmp_path) -> None:  # noqa: ANN001
    """The DAC's gains.yaml has exactly the keys of config/dac_table2.yaml and loads into the controller node's specs."""
    scen = str(_short_scenario(tmp_path))
    doc = _tune(["--scenarios", scen, "--trials", "2", "--out", str(tmp_path / "d")])
    keys = set(P.read_param_file(tmp_path / "d" / "gains.yaml"))
    assert keys == set(P.read_param_file(config_dir() / "dac_table2.yaml"))
    P.resolve(P.read_param_file(tmp_path / "d" / "gains.yaml"), {s.name: s for s in P.CONTROLLER_PARAMS})
    assert doc["controller"] == "dac" and doc["rate_hz"] == 100.0


def test_rdb_storage_url_is_accepted(tmp_path) -> None:  # noqa: ANN001
    """--storage takes an Optuna RDB URL (SQLite here; PostgreSQL alike) and records it in tune.json."""
    scen = str(_short_scenario(tmp_path))
    url = f"sqlite:///{tmp_path / 'study.db'}"
    doc = _tune(["--scenarios", scen, "--controller", "pid", "--trials", "2", "--storage", url,
                 "--study", "s1", "--out", str(tmp_path / "r")])
    assert doc["storage"] == url and doc["n_trials_total"] == 2
    assert len(optuna.load_study(study_name="s1", storage=url).trials) == 2


def test_two_tune_processes_share_one_study(tmp_path) -> None:  # noqa: ANN001
    """Two `baxter-dac tune` processes started separately on one journal file and study share their trials."""
    scen = str(_short_scenario(tmp_path))
    journal = tmp_path / "shared.journal"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    procs = [subprocess.Popen([str(BIN / "baxter-dac"), "tune", "--scenarios", scen, "--controller", "pid",
                               "--trials", "3", "--seed", str(k), "--storage", str(journal), "--study", "shared",
                               "--no-figures", "--out", str(tmp_path / f"p{k}")],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
             for k in range(2)]
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        assert "trial" in err  # the progress bar
    docs = [json.loads((tmp_path / f"p{k}" / "tune.json").read_text()) for k in range(2)]
    assert max(d["n_trials_total"] for d in docs) == 6
    study = optuna.load_study(study_name="shared", storage=optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(journal))))
    assert len(study.trials) == 6


def test_tune_rejects_bad_arguments(tmp_path, capsys) -> None:  # noqa: ANN001
    """Invalid --trials, --duration, --seed, --storage and a missing scenario end with rc 2 and a named reason."""
    assert main(["tune", "--trials", "0", "--out", str(tmp_path)]) == 2
    assert main(["tune", "--duration", "1.0", "--out", str(tmp_path)]) == 2
    assert main(["tune", "--scenarios", "nope.yaml", "--out", str(tmp_path)]) == 2
    assert main(["tune", "--trials", "1", "--seed", "-1", "--out", str(tmp_path)]) == 2
    assert "--seed" in capsys.readouterr().err
    assert main(["tune", "--trials", "1", "--storage", "bogus://x", "--no-progress", "--out", str(tmp_path)]) == 2
    assert "--storage: cannot open 'bogus://x'" in capsys.readouterr().err


@pytest.mark.parametrize(("content", "named"), [
    (b"\x90\x01\xff not text", "(UnicodeDecodeError: "),
    (b"a: 1\n", "(JSONDecodeError: "),
    (b'{"op_code": 0, "worker_id": "w", "study_name": "x", "directions"\n{"op_code": 0}\n', "(JSONDecodeError: "),
    (b'{"op_code": 0, "worker_id": "w", "study_name": "x", "directions"', "(AssertionError: "),  # cut, no newline
])
def test_a_storage_file_that_is_not_a_journal_is_refused_in_one_line(tmp_path, capsys, content, named) -> None:  # noqa: ANN001
    """Random bytes, YAML, a journal cut mid-line: rc 2, the file named, no traceback, no trial run."""
    bad = tmp_path / "x.journal"
    bad.write_bytes(content)
    assert main(["tune", "--trials", "1", "--no-progress", "--no-figures", "--storage", str(bad),
                 "--scenarios", str(_short_scenario(tmp_path)), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"--storage: {bad}: not an Optuna journal file, or a damaged one {named}" in err, err
    assert "Traceback" not in err and err.count("\n") == 1 and not (tmp_path / "o" / "tune.json").exists()


def test_a_training_scenario_that_no_trial_could_run_is_refused_before_the_study(tmp_path, capsys) -> None:  # noqa: ANN001
    """--rate 7 (not whole physics steps) and a 1.5 s scenario: rc 2 with the reason, before a journal exists."""
    scen = str(_short_scenario(tmp_path))
    assert main(["tune", "--trials", "1", "--no-progress", "--rate", "7", "--scenarios", scen,
                 "--out", str(tmp_path / "a")]) == 2
    assert "not a whole number of physics steps" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()
    edge = tmp_path / "edge.yaml"
    edge.write_text(_short_scenario(tmp_path).read_text().replace("duration_s: 1.8", "duration_s: 1.5"))
    assert main(["tune", "--trials", "1", "--no-progress", "--scenarios", str(edge), "--out", str(tmp_path / "b")]) == 2
    assert (f"{edge}: an episode of 1.5 s (duration_s, or the trajectory's end): expected more than 1.5 s (the "
            "metric starts at 1.5 s); give a longer one or --duration" in capsys.readouterr().err)
    assert not (tmp_path / "b").exists()


@pytest.mark.parametrize(("args", "named"), [
    (["--patience", "-1"], "--patience: expected >= 0, got -1"),
    (["--tolerance", "1.0"], "--tolerance: expected 0 <= tolerance < 1, got 1.0"),
    (["--tolerance", "nan"], "--tolerance"),
    (["--sigma0", "0"], "--sigma0: expected 0 < sigma0 <= 1, got 0.0"),
    (["--sigma0", "1.5"], "--sigma0"),
    (["--space", "nope"], "--space: expected one of ['pid23', 'tied'] for dac, got 'nope'"),
    (["--controller", "pid", "--space", "tied"], "--space: expected one of ['default'] for pid"),
    (["--warm-start", "nope.yaml"], "--warm-start: nope.yaml: not found"),
    (["--controller", "pid", "--warm-start", "dac_table2.yaml"], "--warm-start: expected a PID gains file"),
])
def test_tune_refuses_bad_search_options_with_their_reason(tmp_path, capsys, args, named) -> None:  # noqa: ANN001
    """Each invalid sampler/space/convergence option ends with rc 2 and its reason, before any trial runs."""
    assert main(["tune", "--trials", "1", "--no-progress", "--out", str(tmp_path), *args]) == 2
    assert named in capsys.readouterr().err
    assert not (tmp_path / "tune.json").exists()


def test_tied_sigma_and_tpe_options_reach_the_study(tmp_path) -> None:  # noqa: ANN001
    """--space tied, --sampler tpe, --sigma0, --patience are what tune.json reports (and the tied space's dims)."""
    scen = str(_short_scenario(tmp_path))
    doc = _tune(["--scenarios", scen, "--space", "tied", "--sampler", "tpe", "--trials", "3", "--patience", "5",
                 "--sigma0", "0.2", "--out", str(tmp_path / "t")])
    assert doc["space"] == "tied" and doc["sampler"] == "tpe" and doc["warm_start"] is None
    assert doc["convergence"] == {"patience": 5, "tolerance": 0.01, "sigma0": 0.2}
    assert set(doc["search_space"]) == {d.name for d in DacTiedSpace.dims}
    doc = _tune(["--scenarios", scen, "--trials", "2", "--out", str(tmp_path / "p")])
    assert doc["space"] == "pid23" and Path(doc["warm_start"]).name == "pid_tuned_100hz.yaml"
    assert set(doc["search_space"]) == {d.name for d in DacSpace.dims} and len(DacSpace.dims) == 28


def test_shipped_tuned_files_load_as_gains_files() -> None:
    """Each shipped config/*_tuned_*.yaml is a ROS parameter file that resolves against the controller's specs."""
    files = sorted(config_dir().glob("*_tuned_*.yaml"))
    assert any(f.name == "dac_tuned_100hz.yaml" for f in files)
    for f in files:
        values = P.read_param_file(f)
        P.resolve(values, {s.name: s for s in P.CONTROLLER_PARAMS})
        assert values and yaml.safe_load(f.read_text())["/**"]["ros__parameters"]


@pytest.mark.parametrize("kind", ["pid", "tde"])
def test_evaluator_reuses_simulators_without_changing_results(kind: str, tmp_path) -> None:  # noqa: ANN001
    """An episode run twice on the kept simulator gives the same metrics (the simulator is reset and reseeded)."""
    noise = "    noise:\n      q_std_rad: 0.0002\n"
    ev = Evaluator(TuneConfig(kind, [str(_short_scenario(tmp_path, extra=noise))], {}, 0))
    v = ev.space.params(ev.space.start_point())
    assert ev.episode(0, v) == ev.episode(0, v)


# ----- tuning at scale on a real PostgreSQL server -----
PG_PASSWORD = "pg-Secret-4711"  # noqa: S105 - a throwaway server's password: it must appear in no output


def _pg_bindir() -> Path | None:
    found = sorted(Path("/usr/lib/postgresql").glob("*/bin/initdb"))
    return found[-1].parent if found else None


@pytest.fixture
def postgres():  # noqa: ANN201
    """A real PostgreSQL server (Debian's package) in a temporary directory, on a free port, password auth.

    Run as the ``postgres`` user when this is root (initdb refuses root). Yields the URL of a fresh database.
    """
    import pwd
    import shutil
    import socket
    import tempfile

    bindir = _pg_bindir()
    assert bindir is not None, "no PostgreSQL server installed (scripts/setup.sh installs Debian's as root)"
    root = Path(tempfile.mkdtemp(prefix="baxter-dac-pg-"))
    user = pwd.getpwnam("postgres") if os.geteuid() == 0 else None

    def demote() -> None:
        if user is not None:
            os.setgid(user.pw_gid)
            os.setuid(user.pw_uid)

    (root / "pw").write_text(PG_PASSWORD + "\n")
    if user is not None:
        os.chown(root, user.pw_uid, user.pw_gid)
        os.chown(root / "pw", user.pw_uid, user.pw_gid)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "PGPASSWORD": PG_PASSWORD, "LC_ALL": "C"}

    def run(*cmd: str) -> None:
        res = subprocess.run([str(bindir / cmd[0]), *cmd[1:]], preexec_fn=demote, env=env, cwd=root,  # noqa: PLW1509
                             capture_output=True, text=True, timeout=120)
        assert res.returncode == 0, (cmd, res.stdout, res.stderr)

    run("initdb", "-D", str(root / "data"), "-U", "tuner", "--pwfile", str(root / "pw"), "-A", "scram-sha-256",
        "-E", "UTF8", "--locale", "C")  # UTF8: in an SQL_ASCII database psycopg returns text as bytes
    run("pg_ctl", "-D", str(root / "data"), "-l", str(root / "log"), "-w", "-o",
        f"-p {port} -k {root} -c listen_addresses=127.0.0.1", "start")
    try:
        run("createdb", "-h", "127.0.0.1", "-p", str(port), "-U", "tuner", "baxter_tune")
        yield f"postgresql://tuner:{PG_PASSWORD}@127.0.0.1:{port}/baxter_tune"
    finally:
        run("pg_ctl", "-D", str(root / "data"), "-m", "immediate", "-w", "stop")
        shutil.rmtree(root, ignore_errors=True)


def test_tune_processes_started_together_on_a_fresh_postgresql_all_succeed(tmp_path, postgres) -> None:  # noqa: ANN001
    """Three `baxter-dac tune` started at once on a fresh PostgreSQL share one study; no output or file has the password."""
    from baxter_dac.tune import STORAGE_ENV, redact

    scen = str(_short_scenario(tmp_path))
    procs = []
    for k in range(3):
        env = {**os.environ, "MPLBACKEND": "Agg"}
        storage = ["--storage", postgres] if k == 0 else []
        if k:
            env[STORAGE_ENV] = postgres
        procs.append(subprocess.Popen([str(BIN / "baxter-dac"), "tune", "--scenarios", scen, "--controller", "pid",
                                       "--trials", "2", "--seed", str(k), *storage, "--study", "together",
                                       "--no-figures", "--no-progress", "--out", str(tmp_path / f"p{k}")],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env))
    outputs = []
    for p in procs:
        out, err = p.communicate(timeout=600)
        outputs += [out, err]
        assert p.returncode == 0, err
    files = [f.read_text() for k in range(3) for f in (tmp_path / f"p{k}").iterdir() if f.is_file()]
    assert not [t for t in outputs + files if PG_PASSWORD in t]
    docs = [json.loads((tmp_path / f"p{k}" / "tune.json").read_text()) for k in range(3)]
    assert {d["storage"] for d in docs} == {redact(postgres)} and "***" in docs[0]["storage"]
    assert max(d["n_trials_total"] for d in docs) == 6
    assert len(optuna.load_study(study_name="together", storage=postgres).trials) == 6


def test_a_refused_postgresql_connection_names_the_url_without_its_password(tmp_path, capsys) -> None:  # noqa: ANN001
    """A wrong port: rc 2 and the reason, with the URL's password replaced by ***."""
    scen = str(_short_scenario(tmp_path))
    url = f"postgresql://tuner:{PG_PASSWORD}@127.0.0.1:9/baxter_tune"
    rc = main(["tune", "--scenarios", scen, "--controller", "pid", "--trials", "1", "--storage", url,
               "--no-figures", "--no-progress", "--out", str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert rc == 2 and "tuner:***@127.0.0.1:9" in err and PG_PASSWORD not in err, err


# ----------------------------------------------------------------------------- the DAC's space contains its PID
_G = ("shoulder", "elbow", "wrist")


def _inertia() -> np.ndarray:
    from baxter_dac.assembly import effective_inertia

    return effective_inertia(Scenario.load(None))


@settings(max_examples=30, deadline=None)
@given(w=st.lists(st.floats(3.0, 120.0), min_size=3, max_size=3), z=st.lists(st.floats(0.2, 3.0), min_size=3,
                                                                               max_size=3),
       ti=st.lists(st.floats(0.01, 5.0), min_size=3, max_size=3))
def test_every_pid_of_the_pid_space_that_eq23_can_express_is_a_point_of_the_dac_space(w, z, ti) -> None:  # noqa: ANN001
    """A PidSpace point with ωn·T_i ≥ 8ζ maps into DacSpace's bounds and back to the same KP, KI, KD (eq. 23)."""
    inertia = _inertia()
    pid_x = {**{f"omega_n_{g}": a for g, a in zip(_G, w, strict=True)}, **{f"zeta_{g}": a for g, a in zip(_G, z,
                                                                                                       strict=True)},
             **{f"ti_{g}": a for g, a in zip(_G, ti, strict=True)}}
    expressible = all(a * c >= 8 * b for a, b, c in zip(w, z, ti, strict=True))
    pid = PidSpace(inertia).params(pid_x)
    dac = DacSpace(inertia)
    x = dac.from_values(pid)
    for d in dac.dims:
        assert d.low <= x[d.name] <= d.high, d.name
    kp, ki, kd = DacGains.from_mapping({k.removeprefix("dac."): v for k, v in dac.params(x).items()}).equivalent_pid()
    if expressible:
        np.testing.assert_allclose(kp, pid["pid.kp"], rtol=1e-9)
        np.testing.assert_allclose(ki, pid["pid.ki"], rtol=1e-9)
        np.testing.assert_allclose(kd, pid["pid.kd"], rtol=1e-9)
    else:  # the nearest eq. 23 PID: KP and KD kept, KI at its largest, KP²/(4·KD)
        np.testing.assert_allclose(kp, pid["pid.kp"], rtol=1e-9)
        np.testing.assert_allclose(kd, pid["pid.kd"], rtol=1e-9)
        np.testing.assert_allclose(ki, np.minimum(pid["pid.ki"], kp**2 / (4 * kd)), rtol=1e-9)


@settings(max_examples=30, deadline=None)
@given(u=st.lists(st.floats(-1.0, 1.0), min_size=28, max_size=28))
def test_no_point_of_the_dac_space_has_a_pid_beyond_the_am_gm_bound(u) -> None:  # noqa: ANN001
    """Every DacSpace point's f has KP ≥ 2·√(KI·KD) (the eq. 23 bound) and maps back onto itself."""
    dac = DacSpace(_inertia())
    x = {}
    for d, a in zip(dac.dims, u, strict=True):
        lo, hi = np.log(d.low), np.log(d.high)
        x[d.name] = float(np.exp(lo + (a + 1) / 2 * (hi - lo)))
    v = dac.params(x)
    kp, ki, kd = DacGains.from_mapping({k.removeprefix("dac."): a for k, a in v.items()}).equivalent_pid()
    assert np.all(kp >= 2 * np.sqrt(ki * kd) * (1 - 1e-12))
    back = dac.params(dac.from_values(v))
    for k in v:
        np.testing.assert_allclose(back[k], v[k], rtol=1e-7, err_msg=k)


def test_the_dac_with_its_adaptation_off_runs_the_tuned_pid(tmp_path) -> None:  # noqa: ANN001
    """DacSpace from the shipped tuned PID, rates 0: the DAC's episode is the PID's, up to the discretisation.

    f = δ∫r + ρr is eq. 23's PID in continuous time; in discrete time δ·p3·∫ė (trapezoid of the measured ė) is
    not δ·p3·Δe, which moves the worst error by a few percent (0.105° vs 0.109° here), not more.
    """
    from baxter_dac.assembly import ADAPTATION_RATES

    scen = [str(_short_scenario(tmp_path))]
    pid_vals = P.read_param_file(config_dir() / "pid_tuned_100hz.yaml")
    dac = Evaluator(TuneConfig("dac", scen, {}, 0))
    pid = Evaluator(TuneConfig("pid", scen, {}, 0))
    v = dac.space.params(dac.space.from_values(pid_vals))
    v.update({n: [0.0] * 7 for n in ADAPTATION_RATES})
    a, b = dac.episode(0, v), pid.episode(0, {k: pid_vals[k] for k in ("pid.kp", "pid.ki", "pid.kd")})
    assert abs(a["err_deg"] - b["err_deg"]) < 0.1 * b["err_deg"] and b["err_deg"] < 2.0


def test_the_dac_warm_starts_from_the_tuned_pid_by_default() -> None:
    """The DAC's default warm start is the rate's shipped tuned PID; a baseline's its own file; the tied space none."""
    from baxter_dac.tune import default_warm_start

    assert Path(default_warm_start("dac", 100.0)).name == "pid_tuned_100hz.yaml"
    assert Path(default_warm_start("ctc", 100.0)).name == "ctc_tuned_100hz.yaml"
    assert Path(default_warm_start("pid", 1000.0)).name in ("pid_tuned_1khz.yaml", "pid_tuned_100hz.yaml")


def test_robustness_checks_of_a_training_set() -> None:
    """Delay 3 ms, noise ×2 of the set's largest, gains ×1.5/×0.67, amplitude ×1.3; states at 100 Hz only ≥ 500 Hz."""
    from baxter_dac.tune import robustness_checks

    s100 = [Scenario.load("tune_train_wide_2kg.yaml"), Scenario.load("tune_train_wide_noise.yaml")]
    names = [c.name for c in robustness_checks(s100)]
    assert names == ["delay_3ms", "noise_x2", "gains_x1.5", "gains_x0.67", "amplitude_x1.3"]
    noise = dict(robustness_checks(s100)[1].extra)
    assert noise["noise.q_std_rad"] == 2 * float(s100[1]["noise.q_std_rad"]) > 0
    s1k = [Scenario.load("tune_train_1khz_wide_2kg_noise.yaml")]
    checks = {c.name: c for c in robustness_checks(s1k)}
    assert dict(checks["states_100hz"].extra) == {"state_rate_hz": 100.0}
    assert dict(checks["delay_3ms"].extra) == {"command_delay_s": 0.003}


def test_a_screened_trial_is_not_infeasible_and_the_study_stops_when_converged(tmp_path) -> None:  # noqa: ANN001
    """A trial worse than the incumbent is 'screened' (no robustness run), never counted infeasible; patience stops."""
    from baxter_dac.tune import Converged, best_trial, history, trial_status

    cfg = TuneConfig("pid", [str(_short_scenario(tmp_path))], {}, 0)
    ev = Evaluator(cfg)
    study = optuna.create_study()
    good = PidSpace(ev.space.inertia).from_values(P.read_param_file(config_dir() / "pid_tuned_100hz.yaml"))
    study.enqueue_trial(good)
    study.enqueue_trial({**good, **{f"omega_n_{g}": 0.6 * good[f"omega_n_{g}"] for g in _G}})  # soft: larger error
    study.enqueue_trial(good)
    study.enqueue_trial(good)
    study.optimize(_objective(ev), n_trials=10, callbacks=[Converged(2, 0.01)])
    first, soft = study.trials[0], study.trials[1]
    assert trial_status(first) == "feasible" and first.user_attrs["robustness"]
    assert trial_status(soft) == "screened" and "robustness" not in soft.user_attrs
    best, feasible = best_trial(study)
    assert best.number == 0 and feasible  # trial 2 ties it: the first wins
    finished = [t for t in study.trials if t.state != optuna.trial.TrialState.WAITING]
    assert len(finished) == 3  # two finished trials without a 1 % better one after trial 0: stopped
    assert history(study)[0] == [0, first.user_attrs["objective"]]


def test_at_bounds_names_the_dimensions_on_a_bound() -> None:
    """at_bounds: a point on (or within 1 % of the log range of) a bound is named with its side; inside is not."""
    from baxter_dac.tune import at_bounds

    sp = PidSpace(np.ones(7))
    x = sp.start_point()
    assert at_bounds(sp, x) == {}
    x.update(omega_n_elbow=120.0, zeta_wrist=0.2, ti_shoulder=0.01 * (5.0 / 0.01) ** 0.011)
    assert at_bounds(sp, x) == {"omega_n_elbow": "high", "zeta_wrist": "low"}  # ti 1.1 % in: not on the bound


def test_warm_starts_from_gains_with_zeros_map_to_the_nearest_point() -> None:
    """A PD file (Ki = 0) maps to T_i at the space's bound; rates 0 on some joints keep the others' β/α ratio."""
    inertia = _inertia()
    pid = PidSpace(inertia).params(PidSpace(inertia).start_point())
    pd = {**pid, "pid.ki": [0.0] * 7}
    x = PidSpace(inertia).from_values(pd)
    assert all(x[f"ti_{g}"] == 5.0 for g in _G)
    dac = DacSpace(inertia)
    xd = dac.from_values(pd)
    assert all(np.isfinite(v) for v in xd.values()) and all(xd[f"root_{g}"] == 1e4 for g in _G)
    v = dac.params(dac.start_point())
    v["dac.alpha1"] = [0.0, 0.0, *v["dac.alpha1"][2:]]
    v["dac.beta1"] = [0.0, 0.0, *v["dac.beta1"][2:]]
    assert dac.from_values(v)["ratio_beta1"] == pytest.approx(0.1)


def test_a_study_of_another_search_space_is_refused(tmp_path) -> None:  # noqa: ANN001
    """Resuming a study with another space (tied vs pid23) ends with rc 2 and names both spaces."""
    scen = str(_short_scenario(tmp_path))
    _tune(["--scenarios", scen, "--space", "tied", "--trials", "1", "--out", str(tmp_path / "s")])
    assert main(["tune", "--no-progress", "--no-figures", "--scenarios", scen, "--trials", "1",
                 "--out", str(tmp_path / "s")]) == 2


def test_a_converged_study_runs_no_more_trials(tmp_path) -> None:  # noqa: ANN001
    """The same command again on a study that met --patience adds no trial (tune.json's total unchanged)."""
    scen = str(_short_scenario(tmp_path))
    args = ["--scenarios", scen, "--controller", "pid", "--trials", "40", "--patience", "3", "--out",
            str(tmp_path / "c")]
    first = _tune(args)
    assert first["n_trials_total"] < 40 and first["trials_since_improvement"] >= 3
    again = _tune(args)
    assert again["n_trials_total"] == first["n_trials_total"]


def test_the_state_rate_check_divides_any_control_rate() -> None:
    """At ≥ 500 Hz the state-rate check uses 100 Hz, or the nearest rate below it that divides the control rate."""
    from baxter_dac.tune import robustness_checks

    for rate, expected in ((1000.0, 100.0), (500.0, 100.0), (750.0, 93.75), (2000.0, 100.0)):
        s = [Scenario.load("tune_train_1khz_wide_2kg_noise.yaml", {"control_rate_hz": rate})]
        check = next(c for c in robustness_checks(s) if c.name == "states_100hz")
        assert dict(check.extra)["state_rate_hz"] == pytest.approx(expected)
        Scenario.load(None, {"control_rate_hz": rate, **dict(check.extra)}).state_every  # noqa: B018 - divides
    assert "states_100hz" not in [c.name for c in robustness_checks([Scenario.load(None, {"control_rate_hz": 400.0})])]
