"""legged_fall's extensions to rsl-rl-lib 5.x, by subclassing: value-error tracking and task-aware checkpoints."""
