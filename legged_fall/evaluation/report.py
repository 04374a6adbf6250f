"""The evaluation's JSON summary and markdown comparison tables."""

from __future__ import annotations

import json
from pathlib import Path

from legged_fall.evaluation import landing
from legged_fall.evaluation.metrics import PARTS, window_label

OUTCOME_ROWS = [
    ("success_rate", "recovery success rate", "{:.3f}"),
    ("failed_standing_rate", "failed with the base above the success height (stood, still moving)", "{:.3f}"),
    ("episode_return_mean", "episode return, mean", "{:.1f}"),
    ("mean_abs_leg_torque_Nm", "mean |torque| over the leg drives (Nm)", "{:.2f}"),
    ("final_base_height_mean_m", "final base height, mean (m)", "{:.3f}"),
]

DAMAGE_ROWS = [
    ("steps", "env steps in this part", "{:d}"),
    ("base_impulse_sum_mean_Ns", "base contact impulse per episode, sum, mean (N s)", "{:.2f}"),
    ("base_impulse_steps_over_floor", "steps with base impulse >= 0.05 N s", "{:d}"),
    ("base_impulse_over_floor_mean_Ns", "base impulse of those steps, mean (N s)", "{:.3f}"),
    ("peak_base_impulse_mean_Ns", "peak base impulse per episode, mean (N s)", "{:.2f}"),
    ("peak_base_impulse_p95_Ns", "peak base impulse per episode, p95 (N s)", "{:.2f}"),
    ("base_acc_mean_ms2", "base acceleration, mean (m/s^2)", "{:.2f}"),
    ("base_acc_p95_ms2", "base acceleration, p95 over all steps (m/s^2)", "{:.1f}"),
    ("base_acc_p95_peak_over_time_ms2", "base acceleration, max over time of the p95 (m/s^2)", "{:.1f}"),
    ("peak_base_acc_mean_ms2", "peak base acceleration per episode, mean (m/s^2)", "{:.1f}"),
    ("peak_joint_force_mean_N", "peak joint internal force per episode, mean (N)", "{:.0f}"),
    ("peak_joint_force_p95_N", "peak joint internal force per episode, p95 (N)", "{:.0f}"),
    ("peak_leg_joint_force_mean_N", "peak leg joint internal force per episode, mean (N)", "{:.0f}"),
    ("joint_force_p95_in_fall_mean_N", "p95 of joint internal force in an episode, mean (N)", "{:.0f}"),
]


def _cell(fmt: str, value) -> str:
    return "n/a" if value is None else fmt.format(value)


def _table(names: list[str], rows: list[tuple[str, str, str]], get) -> list[str]:
    lines = ["| metric | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for key, label, fmt in rows:
        lines.append(f"| {label} | " + " | ".join(_cell(fmt, get(n).get(key)) for n in names) + " |")
    return lines


def _count_cell(entry: dict | None, key: str = "successes") -> str:
    """successes (or key) / episodes (rate) of a landing class or disabled-period bin; - where it has none."""
    if not entry or not entry["episodes"]:
        return "-"
    rate = entry["success_rate" if key == "successes" else f"{key}_rate"]
    return f"{entry[key]}/{entry['episodes']} ({rate:.3f})"


def write_report(summaries: dict[str, dict], meta: dict, out: Path) -> tuple[Path, Path]:
    out.mkdir(parents=True, exist_ok=True)
    json_path = out / "summary.json"
    meta = {**meta, "landing_classes": landing.DESCRIPTION,
            "parts": {key: heading for key, heading in PARTS}}
    json_path.write_text(json.dumps({"meta": meta, "controllers": summaries}, indent=2))
    names = list(summaries)
    lines = [f"# Evaluation of {meta['task']}: {meta['episodes']} episodes per controller", "",
             f"Command: `{meta['command']}`", ""]
    if meta.get("checkpoint"):
        lines += [f"Checkpoint: `{meta['checkpoint']}`", ""]
    lines += ["## Outcome", ""] + _table(names, OUTCOME_ROWS, lambda n: summaries[n]) + [""]
    for key, heading in PARTS:
        lines += [f"## Damage over the {heading}", ""]
        lines += _table(names, DAMAGE_ROWS, lambda n, key=key: summaries[n][key]) + [""]
    lines += ["## Base acceleration by time after the actuators come back", "",
              "Where in the episode the base accelerates: the catch of the fall, the righting on the ground, the "
              "stand. Cells: p95 / mean over the window's steps (m/s^2).", "",
              "| after the actuators come back | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    windows = [summaries[n]["base_acc_by_window"] for n in names]
    for i, w in enumerate(windows[0]):
        cells = [f"{_cell('{:.1f}', c[i]['p95_ms2'])} / {_cell('{:.1f}', c[i]['mean_ms2'])}" for c in windows]
        lines.append(f"| {window_label(w['from_s'], w['to_s'])} | " + " | ".join(cells) + " |")
    lines += ["", "## Success per landing class", "",
              f"Landing: the {landing.DESCRIPTION}. Cells: successes/episodes (rate).", "",
              "| landing | share | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
    classes = list(dict.fromkeys(c for n in names for c in summaries[n]["landing"]))
    for c in classes:
        share = next((summaries[n]["landing"][c]["share"] for n in names if c in summaries[n]["landing"]), 0.0)
        lines.append(f"| {c} | {share:.3f} | " + " | ".join(_count_cell(summaries[n]["landing"].get(c))
                                                           for n in names) + " |")
    lines += ["", "Upright at the horizon (the base z-axis within 60 deg of up: righted, standing or not), per "
              "landing class. Cells: upright/episodes (rate).", "",
              "| landing | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for c in classes:
        lines.append(f"| {c} | " + " | ".join(_count_cell(summaries[n]["landing"].get(c), "upright")
                                             for n in names) + " |")
    lines += ["", "Success by how long the actuators stayed off at the start (bins (a, b] s); a late return leaves "
              "less of the horizon to stand up in. Cells: successes/episodes (rate).", "",
              "| actuators off | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    periods = [summaries[n]["disabled_period"] for n in names]
    for i, first in enumerate(periods[0]):
        cells = [_count_cell(p[i]) if i < len(p) else "-" for p in periods]
        lines.append(f"| {first['from_s']:.1f}-{first['to_s']:.1f} | " + " | ".join(cells) + " |")
    md_path = out / "summary.md"
    md_path.write_text("\n".join(lines) + "\n")
    return json_path, md_path
