"""rsl_rl's OnPolicyRunner, extended with task-aware checkpoints, env training state and evaluation at saves."""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable

import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner

from rsl_rl_ext.checkpoint import read_checkpoint

BEST_CHECKPOINT = "model_best.pt"


def eval_rank(figures: dict) -> tuple[float, float]:
    """The order of in-training figures, best last: success, a tie broken by the return."""
    return figures["success_rate"], figures["return"]


def is_better(figures: dict[str, float], best: dict | None) -> bool:
    """Whether in-training figures beat the best so far (eval_rank; at a full tie the earlier stays)."""
    return best is None or eval_rank(figures) > eval_rank(best)


class FallRunner(OnPolicyRunner):
    """Stores the task, the resolved configs, the env's training state (curricula) and its episodes in flight in
    every checkpoint.

    With an evaluator, every checkpoint's policy is also scored (deterministic actions on fixed falls), the figures
    are logged under Eval/ at its iteration, and the best scored so far (success, then return) is copied to
    model_best.pt beside it; the record of that best travels in the checkpoints, so a resume keeps it.
    """

    def __init__(self, env: VecEnv, train_cfg: dict, log_dir: str | None, device: str, task: str,
                 env_cfg: dict, evaluator: Callable[[torch.nn.Module], dict[str, float]] | None = None) -> None:
        self.task = task
        self.env_cfg_dict = env_cfg
        self.evaluator = evaluator
        self._evaluated_at: int | None = None
        self.best_eval: dict | None = None  # iteration, checkpoint and figures of the best scored checkpoint
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)

    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        self.alg.start_iteration(self.current_learning_iteration)  # the iteration rsl_rl's loop starts with
        super().learn(num_learning_iterations, init_at_random_ep_len)

    def save(self, path: str, infos: dict | None = None) -> None:
        # scored before it is written, so that the checkpoint's record of the best includes itself
        new_best = False
        if self.evaluator is not None and self._evaluated_at != self.current_learning_iteration:
            figures = self._evaluate()
            new_best = is_better(figures, self.best_eval)
            if new_best:
                self.best_eval = {"iteration": self.current_learning_iteration, "checkpoint": os.path.abspath(path),
                                  **figures}
        infos = {**(infos or {}), "task": self.task, "env_cfg": self.env_cfg_dict, "train_cfg": self.cfg,
                 "env_state": self.env.training_state(), "episodes_in_flight": self.env.in_flight_state(),
                 "episode_log": self.episode_log_state(),
                 # the adaptive schedule's rate lives outside the optimizer's state; actions sample torch's stream
                 "learning_rate": self.alg.learning_rate, "torch_rng_state": torch.get_rng_state(),
                 "best_eval": self.best_eval}
        tmp = f"{path}.tmp"
        super().save(tmp, infos)
        os.replace(tmp, path)  # never leave a half-written checkpoint behind
        if new_best:
            best = os.path.join(os.path.dirname(path), BEST_CHECKPOINT)
            shutil.copyfile(path, f"{best}.tmp")
            os.replace(f"{best}.tmp", best)
            print(f"{BEST_CHECKPOINT}: iteration {self.current_learning_iteration}, the best scored so far", flush=True)

    def episode_log_state(self) -> dict:
        """The logger's windows of ended episodes and the sums of those in flight (Train/mean_reward's inputs)."""
        log = self.logger
        return {"rewbuffer": list(log.rewbuffer), "lenbuffer": list(log.lenbuffer),
                "cur_reward_sum": log.cur_reward_sum.clone(), "cur_episode_length": log.cur_episode_length.clone()}

    def load_episode_log_state(self, state: dict) -> None:
        """Go on with a checkpoint's episode log, with the env's episodes in flight: the logged means follow too."""
        log = self.logger
        log.rewbuffer.extend(state["rewbuffer"])
        log.lenbuffer.extend(state["lenbuffer"])
        log.cur_reward_sum.copy_(state["cur_reward_sum"])
        log.cur_episode_length.copy_(state["cur_episode_length"])

    def _evaluate(self) -> dict[str, float]:
        self._evaluated_at = self.current_learning_iteration
        self.alg.eval_mode()
        figures = self.evaluator(self.alg.get_policy())
        self.alg.train_mode()
        if self.logger.writer is not None:
            for name, value in figures.items():
                self.logger.writer.add_scalar(f"Eval/{name}", value, self.current_learning_iteration)
        print(f"eval at iteration {self.current_learning_iteration}: "
              + ", ".join(f"{k} {v:.3f}" for k, v in figures.items()), flush=True)
        return figures

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True,
             map_location: str | None = None) -> dict:
        read_checkpoint(path, expected_task=self.task, map_location=map_location or "cpu")
        infos = super().load(path, load_cfg, strict, map_location)
        if load_cfg is None or load_cfg.get("iteration", False):
            # model_<i>.pt holds the state after iteration i's update; rsl_rl would run iteration i again (a second,
            # different model_<i>.pt and Eval/ point at i), where the uninterrupted run goes on with i + 1
            self.current_learning_iteration += 1
        if "env_state" in infos:
            self.env.load_training_state(infos["env_state"])
        if "learning_rate" in infos:
            if self.alg.schedule == "adaptive":  # a fixed schedule keeps its config's rate (FallPPO.load)
                self.alg.learning_rate = infos["learning_rate"]
            torch.set_rng_state(infos["torch_rng_state"])
        self.best_eval = infos.get("best_eval")  # checkpoints from before the record: none
        if self.best_eval is not None:
            print(f"the best scored checkpoint so far: iteration {self.best_eval['iteration']} "
                  f"(in-training success {self.best_eval['success_rate']:.3f}), {self.best_eval['checkpoint']}; "
                  f"{BEST_CHECKPOINT} is written again where a checkpoint beats it")
        return infos
