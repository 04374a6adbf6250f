"""Train a registered task with PPO: python legged_fall/scripts/train.py --task=alma_recover."""

from __future__ import annotations

import sys

from legged_fall.utils.cli import base_parser, configure_threads


def main(argv: list[str] | None = None) -> str:
    parser = base_parser(__doc__)
    parser.add_argument("--max_iterations", type=int, default=None)
    parser.add_argument("--resume", action="store_true", help="continue from --load_run/--checkpoint")
    parser.add_argument("--run_name", default=None)
    parser.add_argument("--torch_threads", type=int, default=None, help="torch threads (default: every core)")
    args = parser.parse_args(argv)
    configure_threads(args.torch_threads)

    from legged_fall.training import train

    return str(train(args))


if __name__ == "__main__":
    try:
        main()
    except (KeyError, ValueError, RuntimeError) as err:
        sys.exit(f"error: {err}")
