"""Replay a trained policy: per-episode outcomes, TorchScript/ONNX export, and optionally a video or the viewer."""

from __future__ import annotations

import sys

from legged_fall.utils.cli import base_parser, configure_threads


def main(argv: list[str] | None = None) -> None:
    parser = base_parser(__doc__)
    parser.add_argument("--video", action="store_true", help="write <run>/videos/<checkpoint>.mp4 of env 0")
    parser.add_argument("--viewer", action="store_true", help="open MuJoCo's interactive viewer (needs a display)")
    parser.add_argument("--noise", action="store_true", help="keep the actor's observation noise")
    parser.set_defaults(num_envs=4)
    args = parser.parse_args(argv)
    configure_threads()
    if args.video:
        from legged_fall.utils.render import use_headless_gl

        use_headless_gl()

    from legged_fall.playback import export_policy, load_policy, resolve_checkpoint, rollout
    from legged_fall.utils.render import TrackingRenderer, write_mp4

    choice = resolve_checkpoint(args.task, args.load_run, args.checkpoint, args.experiment_name, args.logs_dir)
    path = choice.path
    loaded = load_policy(args.task, path, num_envs=args.num_envs, device=args.device, overrides=args.override,
                         noise=args.noise, seed=args.seed or 0, out_dir=choice.out_dir)
    print(f"loaded {path}")
    if args.viewer:
        from legged_fall.utils.viewer import view

        view(loaded)
        return
    renderer = TrackingRenderer(loaded.env.sim) if args.video else None
    result = rollout(loaded, renderer)
    for o in result.outcomes:
        print(f"env {o.env_id:3d}  success={'yes' if o.success else 'no ':3s}  final base height "
              f"{o.final_base_height:.3f} m  peak base impulse {o.peak_base_impulse:.2f} N s")
    rate = sum(o.success for o in result.outcomes) / max(len(result.outcomes), 1)
    print(f"success rate {rate:.2f} over {len(result.outcomes)} episodes")
    for kind, p in export_policy(loaded).items():
        print(f"exported {kind}: {p}")
    if renderer is not None:
        video = write_mp4(result.frames, loaded.run_dir / "videos" / f"{path.stem}.mp4", fps=1.0 / loaded.env.dt)
        renderer.close()
        print(f"video: {video}")


if __name__ == "__main__":
    try:
        main()
    except (KeyError, ValueError, RuntimeError) as err:
        sys.exit(f"error: {err}")
