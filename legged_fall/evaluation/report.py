"""The evaluation's JSON summary and markdown comparison table."""

from __future__ import annotations

import json
from pathlib import Path

ROWS = [
    ("success_rate", "recovery success rate", "{:.3f}"),
    ("episode_return_mean", "episode return, mean", "{:.1f}"),
    ("base_impulse_steps_over_floor", "steps with base impulse >= 0.05 N s", "{:d}"),
    ("peak_base_impulse_mean_Ns", "peak base impulse per episode, mean (N s)", "{:.2f}"),
    ("peak_base_impulse_p95_Ns", "peak base impulse per episode, p95 (N s)", "{:.2f}"),
    ("base_acc_mean_ms2", "base acceleration, mean (m/s^2)", "{:.2f}"),
    ("base_acc_p95_peak_over_time_ms2", "base acceleration, max over time of the p95 (m/s^2)", "{:.1f}"),
    ("peak_base_acc_mean_ms2", "peak base acceleration per episode, mean (m/s^2)", "{:.1f}"),
    ("peak_joint_force_mean_N", "peak joint internal force per episode, mean (N)", "{:.0f}"),
    ("peak_joint_force_p95_N", "peak joint internal force per episode, p95 (N)", "{:.0f}"),
    ("joint_force_p95_in_fall_mean_N", "p95 of joint internal force in an episode, mean (N)", "{:.0f}"),
    ("mean_abs_leg_torque_Nm", "mean |torque| over the leg drives (Nm)", "{:.2f}"),
    ("final_base_height_mean_m", "final base height, mean (m)", "{:.3f}"),
]


def write_report(summaries: dict[str, dict], meta: dict, out: Path) -> tuple[Path, Path]:
    out.mkdir(parents=True, exist_ok=True)
    json_path = out / "summary.json"
    json_path.write_text(json.dumps({"meta": meta, "controllers": summaries}, indent=2))
    names = list(summaries)
    lines = [f"# Evaluation of {meta['task']}: {meta['episodes']} episodes per controller", "",
             f"Command: `{meta['command']}`", "",
             "| metric | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for key, label, fmt in ROWS:
        lines.append(f"| {label} | " + " | ".join(fmt.format(summaries[n][key]) for n in names) + " |")
    md_path = out / "summary.md"
    md_path.write_text("\n".join(lines) + "\n")
    return json_path, md_path
