"""The paper's fall-damage and recovery metrics for the policy against the freeze and damp baselines.

python legged_fall/scripts/evaluate.py --task=alma_recover --controllers policy,freeze,damp --episodes 2560

The policy is the latest run of the task (or --load_run / --checkpoint <iteration>), a checkpoint file
(--checkpoint path/to/model.pt), or, with no run at all, the shipped policy resources/policies/<task>/model.pt.
Every controller runs the same falls, built from one config: the checkpoint's, with --override on top.
"""

from __future__ import annotations

import sys

from legged_fall.utils.cli import base_parser, configure_threads


def main(argv: list[str] | None = None):
    parser = base_parser(__doc__)
    parser.add_argument("--controllers", default="policy,freeze,damp",
                        help="comma-separated: policy, freeze, damp, zero_action")
    parser.add_argument("--episodes", type=int, default=2560)
    parser.add_argument("--out", default=None, help="results folder (default: <run>/evaluation/<date-time>)")
    parser.set_defaults(num_envs=512, seed=0)
    args = parser.parse_args(argv)
    configure_threads()

    from legged_fall.evaluation.cli import evaluate

    return evaluate(args)


if __name__ == "__main__":
    try:
        main()
    except (KeyError, ValueError, RuntimeError, NotImplementedError) as err:
        sys.exit(f"error: {err}")
