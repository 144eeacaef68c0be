"""The paper's claims, each checked against a benchmark matrix (cells of :func:`baxter_dac.bench.run_cell`).

:func:`claims` turns the cells into rows ``{"claim", "measured", "verdict"}``: the verdict is
derived from the numbers only (rules in its docstring). A cell is a dict with ``scenario``,
``controller``, ``set`` (``train`` / ``heldout`` / ``bench``), ``summary`` (worst-joint scalars:
``max_abs_error_after_1_5s_deg``, ``peak_torque_share``, ``saturated_share``,
``torque_smoothness_nm_s``, ``diverged``), ``metrics`` (per joint), ``timing`` and
``timing_reference`` (the one-process step times). Pure functions: no simulation here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from baxter_dac.metrics import PAPER_ERROR_BOUND_DEG, PAPER_SETTLING_S

#: Scenario used for the timing pass and as the "paper condition" of the claims.
NOMINAL = "bench_nominal.yaml"
#: The tuned DAC and the equally-tuned decentralized baselines (same tuner, budget, training set).
TUNED_DAC = "dac_tuned"
TUNED_BASELINES = ("pid_tuned", "tde_tuned", "ctc_tuned")
#: The tuned DAC with its adaptation rates 0 (the ablation), and the detuning factors the claims compare at.
NO_ADAPTATION = "dac_tuned_noadapt"
DETUNE_CLAIM_FACTORS = (0.5,)
#: "Ahead" of the ablation: at least this share lower (a difference in the 6th decimal is no gain).
ABLATION_MARGIN = 0.01
#: Scenarios standing for "unknown end-effector mass" and "configuration change" in the claims.
PAYLOAD_SCENARIOS = ("bench_payload_0_5kg", "bench_payload_1kg", "bench_payload_2kg", "bench_payload_change")
CONFIGURATION_SCENARIOS = ("bench_nominal", "bench_fast")
#: Paper numbers (Sec. 5): DAC step time, and the minimum speed-up over the centralized scheme.
PAPER_STEP_MS = 1.02
PAPER_SPEEDUP = 5.0
PAPER_CENTRALIZED_MS = (5.0, 7.0)
#: "Far below the limits": peak |τ| at most this share of the limit, and never clamped.
FAR_BELOW_SHARE = 0.5
#: "Smooth": RMS dτ/dt at most this factor above that of the smoothest reference (see claims).
SMOOTH_FACTOR = 2.0


def _fmt(x: float | None, nd: int = 2) -> str:
    return "—" if x is None or not np.isfinite(x) else f"{x:.{nd}f}"


def _cells_by(results: Sequence[dict]) -> dict[tuple[str, str], dict]:
    return {(c["scenario"], c["controller"]): c for c in results if c.get("summary") is not None}


def _err(cell: dict) -> float:
    s = cell["summary"]
    return float("inf") if s["diverged"] else s["max_abs_error_after_1_5s_deg"]


def _err_text(cell: dict) -> str:
    return "diverged" if cell["summary"]["diverged"] else f"{cell['summary']['max_abs_error_after_1_5s_deg']:.2f}°"


def _verdict_over(cells: Sequence[tuple[str, dict]], bound: float = PAPER_ERROR_BOUND_DEG) -> str:
    """Verdict on "max|e| after 1.5 s < bound" over named cells.

    'holds' if on every cell, 'does not hold' if on at most half of them, else 'depends (fails on ...)'.
    """
    ok = [n for n, c in cells if _err(c) < bound]
    bad = [n for n, c in cells if _err(c) >= bound]
    if not bad:
        return "holds"
    if len(ok) <= len(bad):
        return f"does not hold (< {bound}° only on {', '.join(ok)})" if ok else f"does not hold (≥ {bound}° on all)"
    return f"depends (fails on {', '.join(bad)})"


def claims(results: Sequence[dict]) -> list[dict]:
    """The paper's claims, each ``{"claim", "measured", "verdict"}``, derived from ``results``.

    Rules (all on the DAC):

    1. close tracking: max|e| after 1.5 s < 1.5° on ``bench_nominal`` (the paper's
       condition); "depends" when it holds there but fails on other scenarios (named).
    2. torques: peak |τ| ≤ 50 % of every joint's limit and never clamped on every scenario
       with gravity compensation; smooth: RMS dτ/dt ≤ 2× that of the exact-model CTC
       (its torque follows the trajectory's inverse dynamics) on the same scenario, or of
       the smoothest other controller when no CTC ran.
    3. robustness: max|e| after 1.5 s < 1.5° on every payload scenario (unknown mass) and
       on the nominal and 1.5× faster pick-and-place (configuration change).
    4. speed-up: median step of ``acp`` ÷ median step of ``dac`` (one-process timing) ≥ 5.
    5. step time: the DAC's p99 step time (one-process timing) ≤ 1.02 ms.
    6. better than decentralized PID (untuned): the Table 2 DAC's max|e| after 1.5 s below that
       of ``pid`` (its eq. 23 gains) on every common scenario (scenarios where both diverge are
       left out).
    7. the tuned DAC (``dac_tuned``) below each equally-tuned decentralized baseline
       (``pid_tuned``, ``tde_tuned``, ``ctc_tuned``) on every held-out cell (``set == "heldout"``).

    Verdicts of 6 and 7 (:func:`_compare`): 'holds' (below on every common scenario), 'does not
    hold' (against every baseline on at most half), else 'depends (vs X: holds / mostly / no)'.
    """
    by = _cells_by(results)
    scen = list(dict.fromkeys(c["scenario"] for c in results))
    dac = {s: by[(s, "dac")] for s in scen if (s, "dac") in by}
    out: list[dict] = []

    def add(claim: str, measured: str, verdict: str) -> None:
        out.append({"claim": claim, "measured": measured, "verdict": verdict})

    nominal = NOMINAL.removesuffix(".yaml")
    bound = PAPER_ERROR_BOUND_DEG
    claim1 = f"Close tracking: \\|e\\| < {bound}° after {PAPER_SETTLING_S} s (Sec. 5, Fig. 10)"
    if nominal in dac:
        e_nom = _err(dac[nominal])
        failing = [s for s, c in dac.items() if _err(c) >= bound]
        worst = max(dac, key=lambda s: _err(dac[s]))
        per_joint = dac[nominal]["metrics"]["max_abs_error_after_1_5s_deg"]
        j = int(np.argmax(per_joint))
        meas = (f"DAC on {nominal}: {_fmt(e_nom, 2)}° (joint {dac[nominal]['metrics']['joint_names'][j]}; "
                f"{sum(x >= bound for x in per_joint)}/7 joints ≥ {bound}°); below {bound}° on "
                f"{len(dac) - len(failing)}/{len(dac)} scenarios (worst: {worst}, {_err_text(dac[worst])})")
        if e_nom >= bound:
            verdict = "does not hold"
        elif failing:
            verdict = f"depends (holds on {nominal}; fails on {', '.join(failing)})"
        else:
            verdict = "holds"
        add(claim1, meas, verdict)
    else:
        add(claim1, f"not measured (no DAC run on {nominal})", "not measured")

    claim2 = "Torques far below the limits (50/15 N·m) and smooth (Sec. 4, Fig. 5)"
    gc_scen = [s for s in dac if s != "bench_no_gravity_comp"]
    if gc_scen:
        far = {s: dac[s]["summary"]["peak_torque_share"] <= FAR_BELOW_SHARE
               and dac[s]["summary"]["saturated_share"] == 0.0 for s in dac}
        smooth = {}
        refs = {}
        for s in dac:
            ref = by.get((s, "ctc"))
            if ref is None:
                others = [c for (ss, k), c in by.items()
                          if ss == s and k != "dac" and not c["summary"]["diverged"]]
                ref = min(others, key=lambda c: c["summary"]["torque_smoothness_nm_s"]) if others else None
            if ref is not None:
                refs[s] = ref
                smooth[s] = (dac[s]["summary"]["torque_smoothness_nm_s"]
                             <= SMOOTH_FACTOR * ref["summary"]["torque_smoothness_nm_s"])
        worst_share = max(gc_scen, key=lambda s: dac[s]["summary"]["peak_torque_share"])
        meas = (f"peak \\|τ\\| ≤ {100 * dac[worst_share]['summary']['peak_torque_share']:.0f} % of the limit "
                f"({worst_share}) on the {len(gc_scen)} gravity-compensated scenarios")
        if "bench_no_gravity_comp" in dac:
            ng = dac["bench_no_gravity_comp"]["summary"]
            meas += (f"; without gravity compensation {100 * ng['peak_torque_share']:.0f} %, "
                     f"clamped {100 * ng['saturated_share']:.0f} % of samples")
        if nominal in dac and nominal in refs:
            mine = dac[nominal]["summary"]["torque_smoothness_nm_s"]
            theirs = refs[nominal]["summary"]["torque_smoothness_nm_s"]
            meas += (f"; RMS dτ/dt on {nominal}: DAC {_fmt(mine, 1)} vs "
                     f"{refs[nominal]['controller']} {_fmt(theirs, 1)} N·m/s")
        rough = [s for s in smooth if not smooth[s]]
        if rough:
            meas += "; rough (> 2× reference) on " + ", ".join(
                f"{s} ({_fmt(dac[s]['summary']['torque_smoothness_nm_s'], 0)} vs "
                f"{_fmt(refs[s]['summary']['torque_smoothness_nm_s'], 0)})" for s in rough)
        fails_gc = [s for s in gc_scen if not far[s] or not smooth.get(s, True)]
        if nominal in dac and (not far.get(nominal, False) or not smooth.get(nominal, True)):
            verdict = "does not hold"
        elif fails_gc:
            verdict = f"depends (fails on {', '.join(fails_gc)})"
        else:
            verdict = "holds"
        if "bench_no_gravity_comp" in dac and not far["bench_no_gravity_comp"]:
            verdict += "; needs the robot's gravity compensation"
        add(claim2, meas, verdict)
    else:
        add(claim2, "not measured (no DAC run)", "not measured")

    claim3 = "Robust to configuration change and unknown end-effector mass (Sec. 6 (3), (5))"
    named = [(s, dac[s]) for s in PAYLOAD_SCENARIOS + CONFIGURATION_SCENARIOS if s in dac]
    if named:
        verdict = _verdict_over(named)
        e_nom = _err(dac[nominal]) if nominal in dac else float("nan")
        parts = []
        for s, c in named:
            rel = _err(c) / e_nom if np.isfinite(_err(c)) and e_nom > 0 else float("nan")
            suffix = f" (×{rel:.2f} nominal)" if s != nominal and np.isfinite(rel) else ""
            parts.append(f"{s} {_err_text(c)}{suffix}")
        meas = "DAC max\\|e\\| >1.5 s: " + ", ".join(parts)
        pay = [_err(c) / e_nom for s, c in named if s in PAYLOAD_SCENARIOS and np.isfinite(_err(c)) and e_nom > 0]
        if pay:
            span = f"×{min(pay):.2f}" if abs(max(pay) - min(pay)) < 5e-3 else f"×{min(pay):.2f}–{max(pay):.2f}"
            verdict += f"; with an unknown payload the error grows {span} over nominal"
        if nominal in dac and dac[nominal].get("reference_excursion_deg") is not None:
            meas += f" (the pick-and-place moves a joint through {dac[nominal]['reference_excursion_deg']:.0f}°)"
        add(claim3, meas, verdict)
    else:
        add(claim3, "not measured (no DAC run on a payload or configuration scenario)", "not measured")

    timing = next((c["timing_reference"] for c in results if c.get("timing_reference")), None)
    acp = next((c["timing"] for c in results if c["controller"] == "acp" and c.get("timing")), None)
    claim4 = f"At least {PAPER_SPEEDUP:g}× faster than a centralized model-based adaptive scheme (Sec. 5)"
    if timing and acp:
        ratio = acp["median_us"] / timing["median_us"]
        meas = (f"one-process median step: DAC {timing['median_us']:.1f} µs, ACP (Slotine–Li payload, Pinocchio) "
                f"{acp['median_us']:.1f} µs -> ACP/DAC = {ratio:.2f} (paper: centralized "
                f"{PAPER_CENTRALIZED_MS[0]:g}–{PAPER_CENTRALIZED_MS[1]:g} ms); ACP p99 {acp['p99_us']:.0f} µs "
                f"{'fits' if acp['p99_us'] < 1000 else 'does not fit'} a 1 kHz loop")
        verdict = "holds" if ratio >= PAPER_SPEEDUP else (
            "does not hold (with C++ rigid-body algorithms the centralized step costs "
            f"{ratio:.1f}× the DAC's, not ≥ {PAPER_SPEEDUP:g}×)")
        add(claim4, meas, verdict)
    else:
        add(claim4, "not measured (acp not in the matrix)", "not measured")

    claim5 = f"{PAPER_STEP_MS} ms per control step (Sec. 5)"
    if timing:
        ok = timing["p99_us"] <= PAPER_STEP_MS * 1e3
        meas = (f"DAC step (control law only, Python/numpy): median {timing['median_us']:.1f} µs, p99 "
                f"{timing['p99_us']:.1f} µs = {timing['p99_us'] / (PAPER_STEP_MS * 1e3):.3f} of 1.02 ms")
        add(claim5, meas, "holds (as an upper bound)" if ok else "does not hold")
    else:
        add(claim5, "not measured", "not measured")

    claim6 = "Better than decentralized PID (Sec. 1, 6): Table 2 DAC vs its eq. 23 PID, untuned both"
    row = _compare(by, "dac", ["pid"], list(dac))
    if row:
        add(claim6, *row)
    else:
        add(claim6, "not measured (no dac and pid cells on common scenarios)", "not measured")

    claim7 = ("Tuned DAC ahead of every equally-tuned decentralized baseline (same tuner, budget, training set) "
              "on held-out scenarios")
    held = [c["scenario"] for c in results if c.get("set") == "heldout" and c["controller"] == TUNED_DAC]
    row = _compare(by, TUNED_DAC, list(TUNED_BASELINES), list(dict.fromkeys(held)))
    if row:
        add(claim7, *row)
    else:
        add(claim7, "not measured (no held-out cells of dac_tuned and a tuned baseline)", "not measured")

    claim8 = ("Adaptation earns its place: the tuned DAC ahead of the same gains with every adaptation rate 0 "
              "(f alone, the PID of eq. 23) on held-out scenarios")
    row = _compare(by, TUNED_DAC, [NO_ADAPTATION], list(dict.fromkeys(held)), margin=ABLATION_MARGIN)
    if row:
        add(claim8, *row)
    else:
        add(claim8, f"not measured (no held-out cells of {TUNED_DAC} and {NO_ADAPTATION})", "not measured")

    for factor in DETUNE_CLAIM_FACTORS:
        claim = (f"Detuned: the tuned DAC with all gains ×{factor:g} ahead of every tuned baseline ×{factor:g} "
                 "on held-out scenarios")
        mine = f"{TUNED_DAC}_x{factor:g}"
        held_d = [c["scenario"] for c in results if c.get("set") == "heldout" and c["controller"] == mine]
        row = _compare(by, mine, [f"{b}_x{factor:g}" for b in TUNED_BASELINES], list(dict.fromkeys(held_d)))
        if row:
            add(claim, *row)
        else:
            add(claim, f"not measured (no held-out cells of {mine})", "not measured")
    return out


def _deg(x: float) -> str:
    return "diverged" if not np.isfinite(x) else f"{x:.3f}°"


def _compare(by: dict, mine: str, others: Sequence[str], scenarios: Sequence[str],
             margin: float = 0.0) -> tuple[str, str] | None:
    """(measured, verdict) of "``mine`` below each of ``others``" on the common scenarios (both-diverged left out).

    "Below" is below the other × (1 − ``margin``).

    Verdict: 'holds' if below every other on every common scenario; 'does not hold' if, against
    every other, it wins on at most half; else 'depends (vs X: holds/mostly/no; ...)'.
    """
    parts, verdicts = [], []
    for other in others:
        common = [s for s in scenarios if (s, mine) in by and (s, other) in by
                  and not (by[(s, mine)]["summary"]["diverged"] and by[(s, other)]["summary"]["diverged"])]
        if not common:
            continue
        wins = [s for s in common if _err(by[(s, mine)]) < (1.0 - margin) * _err(by[(s, other)])]
        losses = [s for s in common if s not in wins]
        worst_mine = max(_err(by[(s, mine)]) for s in common)
        worst_other = max(_err(by[(s, other)]) for s in common)
        below = f"more than {100 * margin:g} % below" if margin else "below"
        text = (f"{mine} {below} {other} on {len(wins)}/{len(common)} scenarios (worst {_deg(worst_mine)} vs "
                f"{_deg(worst_other)})")
        if losses and len(losses) <= len(wins):
            text += f", not on {', '.join(losses)}"
        elif wins and losses:
            text += f", only on {', '.join(wins)}"
        parts.append(text)
        verdicts.append((other, wins, losses))
    if not verdicts:
        return None
    if all(not losses for _, _, losses in verdicts):
        verdict = "holds"
    elif all(len(wins) <= len(losses) for _, wins, losses in verdicts):
        verdict = "does not hold"
    else:
        verdict = "depends (" + "; ".join(
            f"vs {o}: {'holds' if not losses else ('mostly' if len(wins) > len(losses) else 'no')}"
            for o, wins, losses in verdicts) + ")"
    return "; ".join(parts), verdict


def claims_table_md(rows: Sequence[dict]) -> str:
    """Markdown table (b): claim | our measurement | verdict."""
    lines = ["| paper claim | our measurement | verdict |", "|---|---|---|"]
    lines += [f"| {r['claim']} | {r['measured']} | {r['verdict']} |" for r in rows]
    return "\n".join(lines)
