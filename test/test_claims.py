"""The claims verdicts (baxter_dac.claims) on hand-made benchmark cells: every verdict of every claim."""

from __future__ import annotations

from baxter_dac.claims import claims, claims_table_md


def cell(scenario: str, controller: str, err: float, *, set_: str = "bench", share: float = 0.2, sat: float = 0.0,
         rough: float = 10.0, diverged: bool = False, timing: dict | None = None) -> dict:
    """A cell as bench.run_cell returns it (only the fields the claims read)."""
    per_joint = [err * 0.5] * 6 + [err]
    c = {"scenario": scenario, "controller": controller, "set": set_, "error": None,
         "summary": {"max_abs_error_after_1_5s_deg": err, "peak_torque_share": share, "saturated_share": sat,
                     "torque_smoothness_nm_s": rough, "diverged": diverged},
         "metrics": {"max_abs_error_after_1_5s_deg": per_joint, "joint_names": [f"j{i}" for i in range(7)]},
         "reference_excursion_deg": 90.0}
    if timing is not None:
        c["timing"] = timing
        c["timing_reference"] = {"controller": "dac", **TIMING["dac"]}
    return c


TIMING = {"dac": {"median_us": 10.0, "p99_us": 20.0}, "acp": {"median_us": 60.0, "p99_us": 90.0}}


def verdict(results: list[dict], start: str) -> dict:
    """The claims row whose text starts with ``start``."""
    rows = claims(results)
    return next(r for r in rows if r["claim"].startswith(start))


def test_close_tracking_holds_depends_and_fails() -> None:
    """Claim 1: holds below 1.5° everywhere; depends when only other scenarios fail; fails on nominal."""
    ok = [cell("bench_nominal", "dac", 0.5), cell("bench_noise", "dac", 1.0)]
    assert verdict(ok, "Close tracking")["verdict"] == "holds"
    mixed = [cell("bench_nominal", "dac", 0.5), cell("bench_noise", "dac", 2.0)]
    assert verdict(mixed, "Close tracking")["verdict"].startswith("depends (holds on bench_nominal; fails on bench_noise")
    bad = [cell("bench_nominal", "dac", 1.6)]
    assert verdict(bad, "Close tracking")["verdict"] == "does not hold"
    assert verdict([cell("bench_noise", "pid", 1.0)], "Close tracking")["verdict"] == "not measured"


def test_torque_claim_far_below_smooth_and_gravity() -> None:
    """Claim 2: far below + smooth holds; a 60 % peak fails; rough vs CTC fails; no gravity comp is flagged."""
    base = [cell("bench_nominal", "dac", 0.5, rough=10.0), cell("bench_nominal", "ctc", 0.5, rough=8.0)]
    assert verdict(base, "Torques")["verdict"] == "holds"
    high = [cell("bench_nominal", "dac", 0.5, share=0.6), cell("bench_nominal", "ctc", 0.5)]
    assert verdict(high, "Torques")["verdict"] == "does not hold"
    rough = [cell("bench_nominal", "dac", 0.5, rough=30.0), cell("bench_nominal", "ctc", 0.5, rough=10.0)]
    row = verdict(rough, "Torques")
    assert row["verdict"] == "does not hold" and "rough" in row["measured"]
    ng = base + [cell("bench_no_gravity_comp", "dac", 0.5, share=1.0, sat=0.2)]
    v = verdict(ng, "Torques")["verdict"]
    assert v.endswith("needs the robot's gravity compensation")


def test_robustness_verdicts() -> None:
    """Claim 3: holds on every payload/configuration scenario; 'depends' with a minority failing; fails on most."""
    names = ("bench_nominal", "bench_fast", "bench_payload_1kg", "bench_payload_2kg")
    assert verdict([cell(n, "dac", 0.5) for n in names], "Robust")["verdict"].startswith("holds")
    one_bad = [cell(n, "dac", 2.0 if n == "bench_payload_2kg" else 0.5) for n in names]
    assert verdict(one_bad, "Robust")["verdict"].startswith("depends (fails on bench_payload_2kg)")
    most_bad = [cell(n, "dac", 0.5 if n == "bench_nominal" else 3.0) for n in names]
    assert verdict(most_bad, "Robust")["verdict"].startswith("does not hold")


def test_speedup_and_step_time_verdicts() -> None:
    """Claims 4 and 5: ACP/DAC ≥ 5 holds (6×), below fails (3×); p99 ≤ 1.02 ms holds, above fails."""
    fast = [cell("bench_nominal", "dac", 0.5, timing=TIMING["dac"]),
            cell("bench_nominal", "acp", 0.5, timing=TIMING["acp"])]
    assert verdict(fast, "At least 5")["verdict"] == "holds"
    assert verdict(fast, "1.02 ms")["verdict"] == "holds (as an upper bound)"
    slow_acp = [cell("bench_nominal", "dac", 0.5, timing=TIMING["dac"]),
                cell("bench_nominal", "acp", 0.5, timing={"median_us": 30.0, "p99_us": 40.0})]
    assert verdict(slow_acp, "At least 5")["verdict"].startswith("does not hold")
    slow = [cell("bench_nominal", "dac", 0.5, timing={"median_us": 900.0, "p99_us": 1500.0})]
    slow[0]["timing_reference"] = {"controller": "dac", "median_us": 900.0, "p99_us": 1500.0}
    assert verdict(slow, "1.02 ms")["verdict"] == "does not hold"
    assert verdict([cell("bench_nominal", "dac", 0.5)], "At least 5")["verdict"] == "not measured"


def test_untuned_pid_comparison_verdicts() -> None:
    """Claim 6: the Table 2 DAC vs its eq. 23 PID: holds, does not hold, 'depends' per comparison; diverged pairs left out."""
    win = [cell("a", "dac", 0.5), cell("a", "pid", 1.0), cell("b", "dac", 0.5), cell("b", "pid", 2.0)]
    assert verdict(win, "Better than decentralized PID")["verdict"] == "holds"
    lose = [cell("a", "dac", 1.5), cell("a", "pid", 1.0), cell("b", "dac", 2.5), cell("b", "pid", 2.0)]
    assert verdict(lose, "Better than decentralized PID")["verdict"] == "does not hold"
    both_div = [cell("a", "dac", 0.5), cell("a", "pid", 1.0),
                cell("b", "dac", 99.0, diverged=True), cell("b", "pid", 99.0, diverged=True)]
    row = verdict(both_div, "Better than decentralized PID")
    assert row["verdict"] == "holds" and "1/1" in row["measured"]


def test_tuned_comparison_uses_heldout_cells_only() -> None:
    """Claim 7: tuned DAC vs each tuned baseline on held-out cells: holds / depends (vs X: mostly, no) / not measured."""
    def h(s: str, k: str, e: float) -> dict:
        return cell(s, k, e, set_="heldout")

    cells = [h(s, "dac_tuned", 0.2) for s in "abc"]
    cells += [h(s, "pid_tuned", 0.5) for s in "abc"] + [h(s, "tde_tuned", 0.3) for s in "abc"]
    # a training cell where the DAC loses must not count
    cells += [cell("t", "dac_tuned", 2.0, set_="train"), cell("t", "pid_tuned", 0.1, set_="train")]
    assert verdict(cells, "Tuned DAC ahead")["verdict"] == "holds"
    mixed = cells + [h("d", "dac_tuned", 0.4), h("d", "tde_tuned", 0.3), h("d", "pid_tuned", 0.5),
                     h("e", "dac_tuned", 0.4), h("e", "ctc_tuned", 0.1)]
    v = verdict(mixed, "Tuned DAC ahead")["verdict"]
    assert v == "depends (vs pid_tuned: holds; vs tde_tuned: mostly; vs ctc_tuned: no)"
    assert verdict(cells[:3], "Tuned DAC ahead")["verdict"] == "not measured"


def test_claims_table_has_one_row_per_claim() -> None:
    """claims_table_md renders a header and one row per claim."""
    rows = claims([cell("bench_nominal", "dac", 0.5)])
    md = claims_table_md(rows)
    assert md.count("\n") == len(rows) + 1 and md.startswith("| paper claim |")


def test_comparison_names_a_diverged_worst_case() -> None:
    """A diverged baseline cell shows as 'diverged' in the measured text (not as a missing number)."""
    cells = [cell("a", "dac", 0.5), cell("a", "pid", 99.0, diverged=True)]
    row = verdict(cells, "Better than decentralized PID")
    assert row["verdict"] == "holds" and "vs diverged" in row["measured"]


def test_adaptation_and_detuning_claims_from_their_cells() -> None:
    """Claim 8 compares the tuned DAC with its adaptation-off cell; claim 9 the ×0.5 cells; both ways and unmeasured."""
    held = ("heldout_a", "heldout_b")
    wins = [cell(s, "dac_tuned", 0.3, set_="heldout") for s in held] + \
        [cell(s, "dac_tuned_noadapt", 0.4, set_="heldout") for s in held]
    assert verdict(wins, "Adaptation earns")["verdict"] == "holds"
    loses = [cell(s, "dac_tuned", 0.3, set_="heldout") for s in held] + \
        [cell(s, "dac_tuned_noadapt", 0.3, set_="heldout") for s in held]  # a tie is not a win
    assert verdict(loses, "Adaptation earns")["verdict"] == "does not hold"
    assert verdict(wins[:2], "Adaptation earns")["verdict"] == "not measured"
    tiny = [cell(s, "dac_tuned", 0.3, set_="heldout") for s in held] + \
        [cell(s, "dac_tuned_noadapt", 0.3 * 1.005, set_="heldout") for s in held]  # 0.5 % lower: within the margin
    row = verdict(tiny, "Adaptation earns")
    assert row["verdict"] == "does not hold" and "more than 1 % below" in row["measured"]
    detuned = [cell(s, "dac_tuned_x0.5", 1.2, set_="heldout") for s in held] + \
        [cell(s, f"{b}_x0.5", e, set_="heldout") for s in held for b, e in
         (("pid_tuned", 6.5), ("tde_tuned", 2.0), ("ctc_tuned", 1.0))]
    row = verdict(detuned, "Detuned: the tuned DAC with all gains ×0.5")
    assert row["verdict"].startswith("depends") and "vs ctc_tuned_x0.5: no" in row["verdict"]
    assert verdict([cell("heldout_a", "dac_tuned_x0.5", 1.0, set_="heldout")],
                   "Detuned")["verdict"] == "not measured"
