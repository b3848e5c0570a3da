"""``foa eval``: the paper's comparison (section IV, Fig. 7) on any dataset with truth sidecars.

Methods, on the same recordings:
- ``verbal-foa``: foa's pipeline;
- ``no-foa``: the same grasp-release detector over every detected object,
  with no target-name or attribute filter (what spatial noise does);
- ``bsn``: a BSN-style temporal boundary network (bsn.py), trained on clean
  recordings, given per-frame features and the target's class.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli.config import Config
from foa_cli.recording.reader import Recording
from foa_cli.stages.detect.stage import grasp_release_steps

CONDITIONS = ("clean", "spatial", "temporal", "both", "moved")


@dataclass(frozen=True)
class Outcome:
    """One method on one recording: signed errors (s), hand, release position error (m); None when not found."""

    recording: str
    scenario: str
    condition: str
    method: str
    grasp_err: Optional[float]
    release_err: Optional[float]
    hand_ok: Optional[bool]
    release_pos_err: Optional[float]
    error: str = ""
    kinematics: str = ""  # the synthesizer's kinematic variant (truth "kinematics": contact, tracker rate)
    step: int = 1  # which of the instruction's steps (1: the first, which the per-condition tables score)
    steps: int = 1  # how many steps the instruction has


def truth_of(rec: Path) -> Optional[dict[str, Any]]:
    """The NAME.truth.json beside a recording, or None."""
    path = rec.with_name(rec.stem + ".truth.json")
    return json.loads(path.read_text()) if path.exists() else None


def truth_steps(truth: dict[str, Any]) -> list[dict[str, Any]]:
    """The truth's steps, in order; a truth written before steps were: its one manipulation."""
    return list(truth.get("steps") or [{"grasp": truth["grasp"], "release": truth["release"], "hand": truth["hand"]}])


def outcome(rec: str, truth: dict[str, Any], method: str, grasp: Optional[dict[str, Any]], release: Optional[dict[str, Any]],
            error: str = "", step: int = 1) -> Outcome:
    """Errors of a method's grasp and release against the truth (of its ``step``, 1 the first)."""
    steps = truth_steps(truth)
    want = steps[step - 1]
    g = None if grasp is None else (grasp["stamp_ns"] - want["grasp"]["stamp_ns"]) / 1e9
    r = None if release is None else (release["stamp_ns"] - want["release"]["stamp_ns"]) / 1e9
    hand = None if grasp is None or "hand" not in grasp else grasp["hand"] == want["hand"]
    pos = None
    target = truth.get("target", {}) if step == 1 else want
    if release is not None and release.get("position") is not None and "release_position" in target:
        pos = float(np.linalg.norm(np.array(release["position"]) - np.array(target["release_position"])))
    kin = truth.get("kinematics") or {}
    variant = f"{kin['contact']} {kin['skeleton_hz']:g} Hz" if "contact" in kin else ""
    return Outcome(rec, truth["scenario"], truth["condition"], method, g, r, hand, pos, error, variant, step, len(steps))


def step_outcomes(rec: str, truth: dict[str, Any], method: str,
                  events: list[tuple[Optional[dict[str, Any]], Optional[dict[str, Any]]]], error: str = "") -> list[Outcome]:
    """One outcome per step of the truth: the method's k-th step's events against the truth's k-th."""
    n = len(truth_steps(truth))
    events = list(events[:n]) + [(None, None)] * (n - len(events))
    return [outcome(rec, truth, method, g, r, error, k + 1) for k, (g, r) in enumerate(events)]


def no_foa(arrays: dict[str, Any], rec: Recording, cfg: Config, steps: int = 1) -> list[tuple[Optional[dict[str, Any]], Optional[dict[str, Any]]]]:
    """The grasp-release detector over every detected object with a 3D position (no FoA filter), as detect runs it.

    With no names it cannot tell the steps' objects apart: each of the ``steps`` takes every detection, and the
    joint assignment gives them the manipulations in time order.
    """
    every = np.all(np.isfinite(arrays["xyz"]), axis=1) & (arrays["score"] >= cfg.select.foa.min_score)
    results, _, _ = grasp_release_steps(rec, arrays, np.repeat(every[None, :], steps, axis=0), cfg)

    def event(c: Any) -> Optional[dict[str, Any]]:
        return None if c is None else {"stamp_ns": c.event_ns, "hand": c.hand, "position": list(c.position)}

    return [(event(r.grasp), event(r.release)) for r in results]


def sequence_rows(outcomes: list[Outcome]) -> list[dict[str, Any]]:
    """Per scenario, condition, number of steps and method: how often every step was within 0.2 s (the whole
    sequence right), and each step's share within 0.2 s."""
    groups: dict[tuple[str, str, int, str], dict[str, list[Outcome]]] = {}
    for o in outcomes:
        groups.setdefault((o.scenario, o.condition, o.steps, o.method), {}).setdefault(o.recording, []).append(o)
    order = {c: i for i, c in enumerate(CONDITIONS)}
    rows = []
    for (scenario, condition, steps, method), recs in sorted(groups.items(), key=lambda kv: (kv[0][0], order.get(kv[0][1], 9), kv[0][2], kv[0][3])):
        def ok(o: Outcome) -> bool:
            return o.grasp_err is not None and o.release_err is not None and abs(o.grasp_err) <= 0.2 and abs(o.release_err) <= 0.2

        per_step = [sum(ok(o) for items in recs.values() for o in items if o.step == k) / len(recs) for k in range(1, steps + 1)]
        rows.append({"scenario": scenario, "condition": condition, "steps": steps, "method": method, "recordings": len(recs),
                     "sequence_within_0.2": sum(all(ok(o) for o in items) for items in recs.values()) / len(recs),
                     "step_within_0.2": per_step})
    return rows


def sequence_table(rows: list[dict[str, Any]]) -> str:
    """The sequence rows as a Markdown table: a step is right when both its grasp and its release are within 0.2 s."""
    lines = ["| scenario | condition | steps | method | n | whole sequence ≤0.2 s | each step ≤0.2 s |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        each = " / ".join(f"{100 * v:.0f}%" for v in r["step_within_0.2"])
        lines.append(f"| {r['scenario']} | {r['condition']} | {r['steps']} | {r['method']} | {r['recordings']} | "
                     f"{100 * r['sequence_within_0.2']:.0f}% | {each} |")
    return "\n".join(lines) + "\n"


def summarise(outcomes: list[Outcome], group: str = "condition") -> list[dict[str, Any]]:
    """Per scenario, condition (or ``group="kinematics"``: kinematic variant) and method: the figures of the report."""
    groups: dict[tuple[str, str, str], list[Outcome]] = {}
    for o in outcomes:
        groups.setdefault((o.scenario, getattr(o, group), o.method), []).append(o)
    rows = []
    order = {c: i for i, c in enumerate(CONDITIONS)}
    for (scenario, condition, method), items in sorted(groups.items(), key=lambda kv: (kv[0][0], order.get(kv[0][1], 9), kv[0][1], kv[0][2])):
        row: dict[str, Any] = {"scenario": scenario, group: condition, "method": method, "recordings": len(items),
                               "failures": sum(1 for o in items if o.grasp_err is None or o.release_err is None)}
        for key in ("grasp", "release"):
            errs = [getattr(o, f"{key}_err") for o in items]
            found = np.array([e for e in errs if e is not None])
            row[f"{key}_median_abs_s"] = float(np.median(np.abs(found))) if len(found) else None
            row[f"{key}_p90_abs_s"] = float(np.percentile(np.abs(found), 90)) if len(found) else None
            row[f"{key}_median_signed_s"] = float(np.median(found)) if len(found) else None
            for lim in (0.1, 0.2):
                row[f"{key}_within_{lim}"] = sum(1 for e in errs if e is not None and abs(e) <= lim) / len(items)
        hands = [o.hand_ok for o in items if o.hand_ok is not None]
        row["hand_accuracy"] = sum(hands) / len(hands) if hands else None
        pos = [o.release_pos_err for o in items if o.release_pos_err is not None]
        row["release_position_median_m"] = float(np.median(pos)) if pos else None
        rows.append(row)
    return rows


TABLE_HEAD = ("scenario", "condition", "method", "n", "fail", "grasp med abs (s)", "grasp p90 (s)", "grasp ≤0.1 s",
              "grasp ≤0.2 s", "grasp med signed (s)", "release med abs (s)", "release p90 (s)", "release ≤0.1 s",
              "release ≤0.2 s", "release med signed (s)", "hand", "release pos (m)")


def table_cells(row: dict[str, Any]) -> list[str]:
    """One report row as the cells under TABLE_HEAD: seconds and metres to 3 places, shares in percent."""
    def num(v: Optional[float]) -> str:
        return "—" if v is None else f"{v:.3f}"

    def pct(v: Optional[float]) -> str:
        return "—" if v is None else f"{100 * v:.0f}%"

    cells = [row["scenario"], row.get("condition", row.get("kinematics", "")), row["method"], str(row["recordings"]), str(row["failures"])]
    for key in ("grasp", "release"):
        cells += [num(row[f"{key}_median_abs_s"]), num(row[f"{key}_p90_abs_s"]), pct(row[f"{key}_within_0.1"]),
                  pct(row[f"{key}_within_0.2"]), num(row[f"{key}_median_signed_s"])]
    return cells + [pct(row["hand_accuracy"]), num(row["release_position_median_m"])]


def markdown_table(rows: list[dict[str, Any]], group: str = "condition") -> str:
    """The report's rows as a Markdown table (report.md), for a README or a paper's notes."""
    head = [group if h == "condition" else h for h in TABLE_HEAD]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(table_cells(r)) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def histogram_figure(outcomes: list[Outcome]) -> bytes:
    """Stacked histograms of the timing errors, like the paper's Fig. 7: a column per method, rows grasp and release."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = sorted({o.method for o in outcomes}, key=lambda m: ("verbal-foa", "no-foa", "bsn").index(m) if m in ("verbal-foa", "no-foa", "bsn") else 9)
    bins = np.linspace(-1.5, 1.5, 31)
    fig, axes = plt.subplots(2, len(methods), figsize=(4 * len(methods), 6), sharex=True, squeeze=False)
    for col, method in enumerate(methods):
        for row, key in enumerate(("grasp", "release")):
            ax = axes[row, col]
            stacks = [np.clip([getattr(o, f"{key}_err") for o in outcomes if o.method == method and o.condition == c
                               and getattr(o, f"{key}_err") is not None], -1.5, 1.5) for c in CONDITIONS]
            ax.hist(stacks, bins=bins, stacked=True, label=list(CONDITIONS))
            ax.axvline(0, color="black", lw=0.8)
            ax.set_title(f"{method}: {key}")
            if row == 1:
                ax.set_xlabel("error (s)")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()
