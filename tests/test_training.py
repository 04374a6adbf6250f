"""The training recipe's machinery: critic scale, curricula and resume state in checkpoints, in-training evaluation."""

from pathlib import Path

import pytest
import torch
import yaml
from rsl_rl.extensions import Symmetry

import legged_fall.tasks  # noqa: F401
from benchmarks import best_checkpoint_replay
from legged_fall import ROOT_DIR
from legged_fall.configs.base_config import to_dict
from legged_fall.playback import env_cfg_from_checkpoint
from legged_fall.registry import make_cfgs, make_env
from legged_fall.scripts import learning_curve, train
from legged_fall.training import make_evaluator, resolve_cfgs, rsl_rl_cfg
from legged_fall.utils import runs
from legged_fall.utils.cli import base_parser
from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint
from rsl_rl_ext.runner import BEST_CHECKPOINT, FallRunner, is_better
from rsl_rl_ext.symmetry import SharedForwardSymmetry
from rsl_rl_ext.value_error import EpisodeValueError

SHORT = ["env.env.num_envs=16", "env.sim.nthread=1", "env.env.episode_length_s=0.6",
         "env.init_state.actuators_disabled_s=[0.04, 0.1]", "env.rewards.task_window_s=0.3",
         "train.runner.num_steps_per_env=20", "train.runner.eval_episodes=0"]


def _runner(overrides: list[str]) -> FallRunner:
    env_cfg, train_cfg = make_cfgs("alma_recover", overrides)
    torch.manual_seed(0)
    env = make_env("alma_recover", env_cfg, seed=0)
    return FallRunner(env, rsl_rl_cfg(train_cfg), None, "cpu", "alma_recover", to_dict(env_cfg))


def _relative_value_error(runner: FallRunner, steps: int = 120) -> float:
    """Mean squared (value - discounted return) over whole episodes, relative to the mean squared return."""
    env, critic = runner.env, runner.alg.critic
    tracker = EpisodeValueError(env.num_envs, runner.alg.gamma, "cpu")
    returns = EpisodeValueError(env.num_envs, runner.alg.gamma, "cpu")  # error of a zero critic: E[G^2]
    errors, scales = [], []
    with torch.inference_mode():
        obs = env.reset()
        for _ in range(steps):
            values = critic(obs).squeeze(-1)
            obs, reward, done, _ = env.step(runner.alg.get_policy()(obs))
            error = tracker.add(values, reward, done)
            scale = returns.add(torch.zeros_like(values), reward, done)
            if error is not None:
                errors.append(float(error))
                scales.append(float(scale))
    return sum(errors) / sum(scales)


def test_the_critic_reaches_the_return_scale_within_a_few_iterations():
    runner = _runner(SHORT)
    runner.learn(8)
    assert _relative_value_error(runner) < 0.3
    # the defect it guards against: raw returns with a clipped value loss leave the critic far behind
    slow = _runner([*SHORT, "env.rewards.return_scale=1.0", "train.algorithm.use_clipped_value_loss=true"])
    slow.learn(8)
    assert _relative_value_error(slow) > 0.6


def test_the_critic_trains_at_its_own_fixed_rate_while_the_kl_schedule_moves_the_actors():
    runner = _runner([*SHORT, "train.algorithm.critic_learning_rate=2e-3", "train.algorithm.desired_kl=1e-6"])
    runner.learn(2)
    actor_group, critic_group = runner.alg.optimizer.param_groups
    assert runner.alg.learning_rate < 1e-3  # a tiny KL target drove the actor's rate down
    assert actor_group["lr"] == runner.alg.learning_rate
    assert critic_group["lr"] == 2e-3
    assert {id(p) for p in critic_group["params"]} == {id(p) for p in runner.alg.critic.parameters()}


def test_a_resume_trains_the_critic_at_the_configs_rate_not_the_checkpoints(tmp_path):
    runner = _runner([*SHORT, "train.algorithm.critic_learning_rate=2e-3"])
    runner.learn(1)
    runner.save(str(tmp_path / "model_0.pt"))
    steps = float(runner.alg.optimizer.state[runner.alg.optimizer.param_groups[1]["params"][0]]["step"])
    resumed = _runner([*SHORT, "train.algorithm.critic_learning_rate=3e-4"])
    resumed.load(str(tmp_path / "model_0.pt"))
    resumed.learn(1)
    critic_group = resumed.alg.optimizer.param_groups[1]
    assert critic_group["lr"] == 3e-4
    assert float(resumed.alg.optimizer.state[critic_group["params"][0]]["step"]) == 2 * steps  # Adam's state came back


def test_actions_of_the_disabled_phase_get_no_advantage_and_the_rest_keep_theirs():
    runner = _runner([*SHORT, "train.algorithm.mask_disabled_actions=true",
                      "env.init_state.actuators_disabled_s=[0.05, 0.15]"])
    runner.learn(1)
    storage = runner.alg.storage  # the iteration's rollout stays in it after the update
    advantages = storage.advantages.squeeze(-1)
    enabled = storage.observations["mdp"][..., 1]  # whether the drives act in the step the observation starts
    assert (advantages[enabled == 0] == 0).all() and (enabled == 0).sum() > 16
    assert (advantages[enabled == 1] != 0).float().mean() > 0.99


def _logging(update, logged: list[dict]):
    """update, appending each call's losses to logged."""
    def logged_update() -> dict:
        logged.append(update())
        return logged[-1]
    return logged_update


def test_the_stillness_loss_brings_the_mean_actions_of_consecutive_standing_states_together():
    def trained(coef: float) -> FallRunner:
        runner = _runner([*SHORT, f"train.algorithm.stillness_loss={{coef: {coef}, max_pairs: 256}}"])
        runner.learn(3)
        return runner

    def distance(runner: FallRunner, obs, step, env) -> float:
        """Mean distance between the runner's mean actions in the pairs' first and second states."""
        with torch.no_grad():
            actor = runner.alg.actor
            return float((actor(obs[step + 1, env]) - actor(obs[step, env])).norm(dim=-1).mean())

    plain, still = trained(0.0), trained(100.0)  # the same draws: a zero coefficient adds a zero gradient
    assert still.alg.standing is not None and float(still.alg.standing.sum()) > 0  # the env reports standing steps
    step, env = plain.alg.standing_pairs().unbind(-1)
    assert len(step) > 20  # the standing starts of the curriculum
    obs = plain.alg.storage.observations
    assert distance(still, obs, step, env) < 0.5 * distance(plain, obs, step, env)


def test_the_mirror_loss_from_the_shared_forward_is_rsl_rl_libs_and_leaves_training_unchanged():
    runs = {}
    for symmetry_class in (Symmetry, SharedForwardSymmetry):
        runner = _runner(SHORT)
        shared = runner.alg.symmetry
        assert type(shared) is SharedForwardSymmetry  # FallPPO's default
        runner.alg.symmetry = symmetry_class(shared.env, shared.data_augmentation_func, True, False, 0.0)
        logged = []
        runner.alg.update = _logging(runner.alg.update, logged)
        runner.learn(2)
        runs[symmetry_class] = (logged, [p.detach().clone() for p in runner.alg.actor.parameters()])
    (reference_losses, reference_actor), (losses, actor) = runs[Symmetry], runs[SharedForwardSymmetry]
    assert [d["symmetry"] for d in losses] == [d["symmetry"] for d in reference_losses]
    assert all(d["symmetry"] > 0 for d in losses)  # a random actor is not mirror-symmetric
    assert [d["surrogate"] for d in losses] == [d["surrogate"] for d in reference_losses]
    assert all(torch.equal(a, b) for a, b in zip(actor, reference_actor, strict=True))


def test_the_action_std_cap_holds_from_its_iteration_on_and_after_a_resume(tmp_path):
    cap = ["train.algorithm.action_std_cap={max: 0.3, from_iteration: 2}"]

    def capped_runner() -> FallRunner:
        runner = _runner([*SHORT, *cap])
        with torch.no_grad():
            runner.alg.actor.distribution.std_param.fill_(0.8)  # above the cap, as the lineage's was when capped
        return runner

    def sampled_std(runner: FallRunner) -> float:
        """The std the policy samples its actions with now."""
        actor = runner.alg.get_policy()
        with torch.no_grad():
            actor(runner.env.get_observations(), stochastic_output=True)
        return float(actor.output_std.mean())

    runner = capped_runner()
    runner.learn(2)  # iterations 0 and 1: not capped; the next one is
    _, collected_std = runner.alg.storage.distribution_params  # iteration 1's rollout stays in the storage
    assert float(collected_std.min()) > 0.7
    assert runner.alg.iteration == 2 and sampled_std(runner) == pytest.approx(0.3)
    assert float(runner.alg.actor.distribution.std_param.mean()) > 0.7  # clamped where used, not overwritten
    runner.save(str(tmp_path / "model_1.pt"))  # after iteration 1
    resumed = capped_runner()
    assert sampled_std(resumed) > 0.7
    resumed.load(str(tmp_path / "model_1.pt"))
    resumed.learn(1)  # iteration 2, capped
    _, collected_std = resumed.alg.storage.distribution_params
    assert float(collected_std.max()) == pytest.approx(0.3)


def test_a_fixed_schedule_resumes_at_the_configs_rate_not_the_checkpoints(tmp_path):
    adaptive = _runner([*SHORT, "train.algorithm.desired_kl=1e-6"])  # every update cuts the actor's rate
    adaptive.learn(2)
    saved_rate = adaptive.alg.optimizer.param_groups[0]["lr"]
    assert saved_rate < 1e-3 / 2
    adaptive.save(str(tmp_path / "model_1.pt"))
    fixed = _runner([*SHORT, "train.algorithm.schedule=fixed", "train.algorithm.learning_rate=2e-4"])
    fixed.load(str(tmp_path / "model_1.pt"))
    actor_group, critic_group = fixed.alg.optimizer.param_groups
    assert fixed.alg.learning_rate == actor_group["lr"] == pytest.approx(2e-4)
    assert critic_group["fixed_lr"] == pytest.approx(1e-3)
    fixed.learn(1)
    assert fixed.alg.optimizer.param_groups[0]["lr"] == pytest.approx(2e-4)


def test_resume_goes_on_exactly_as_the_uninterrupted_run(tmp_path):
    # a fade gate (5 m: never armed) keeps a mean of the ended episodes' heights: it must come back too; an
    # evaluation at every save must not move the streams the training draws from
    args = ["--task=alma_recover", "--logs_dir", str(tmp_path), "--seed", "3",
            *[a for o in [*SHORT, "env.curriculum.fade_gate.min_final_base_height=5.0", "train.runner.eval_episodes=4"]
              for a in ("--override", o)]]
    run = train.main([*args, "--max_iterations", "2"])
    first = torch.load(f"{run}/model_1.pt", weights_only=False)
    assert first["infos"]["env_state"]["curriculum"]["steps"] == 2 * 20
    runner = _runner(SHORT)
    runner.load(f"{run}/model_1.pt")
    assert runner.current_learning_iteration == 2  # model_1.pt: after iteration 1; the next one is 2
    assert runner.env.curriculum.steps == 40
    assert first["infos"]["env_state"]["curriculum"]["gate_height"] is not None
    assert runner.env.curriculum.state_dict() == first["infos"]["env_state"]["curriculum"]  # the gate's mean too
    assert runner.alg.learning_rate == first["infos"]["learning_rate"]
    assert torch.equal(runner.env.generator.get_state(), first["infos"]["env_state"]["generator"])
    assert torch.equal(torch.get_rng_state(), first["infos"]["torch_rng_state"])
    resumed = train.main([*args, "--max_iterations", "1", "--resume", "--load_run", run.split("/")[-1]])
    second = torch.load(f"{resumed}/model_2.pt", weights_only=False)
    # the resumed run goes on with the episodes in flight: its next iteration is the uninterrupted run's, bit for bit
    uninterrupted = torch.load(f"{train.main([*args, '--max_iterations', '3'])}/model_2.pt", weights_only=False)
    assert second["iter"] == uninterrupted["iter"] == 2
    for key in ("actor_state_dict", "critic_state_dict"):
        for name, value in uninterrupted[key].items():
            assert torch.equal(second[key][name], value), f"{key}.{name}"
    assert second["infos"]["env_state"]["curriculum"] == uninterrupted["infos"]["env_state"]["curriculum"]
    assert second["infos"]["env_state"]["curriculum"]["steps"] == 3 * 20
    assert torch.equal(second["infos"]["torch_rng_state"], uninterrupted["infos"]["torch_rng_state"])
    assert torch.equal(second["infos"]["episodes_in_flight"]["sim"]["qpos"],
                       uninterrupted["infos"]["episodes_in_flight"]["sim"]["qpos"])
    log, uninterrupted_log = second["infos"]["episode_log"], uninterrupted["infos"]["episode_log"]
    assert log["rewbuffer"] == uninterrupted_log["rewbuffer"] and len(log["rewbuffer"]) >= 8  # Train/mean_reward
    assert torch.equal(log["cur_reward_sum"], uninterrupted_log["cur_reward_sum"])


def test_a_resume_with_other_num_envs_starts_fresh_falls_and_says_why(tmp_path, capsys):
    args = ["--task=alma_recover", "--logs_dir", str(tmp_path), *[a for o in SHORT for a in ("--override", o)]]
    run = train.main([*args, "--max_iterations", "1"])
    resumed = train.main([*args, "--max_iterations", "1", "--num_envs", "8", "--resume", "--load_run",
                          run.split("/")[-1]])
    assert "do not fit this env" in capsys.readouterr().out
    checkpoint = torch.load(f"{resumed}/model_1.pt", weights_only=False)
    assert checkpoint["infos"]["episodes_in_flight"]["sim"]["qpos"].shape[0] == 8


def test_a_checkpoint_older_than_the_fade_gate_resumes_and_replays_without_it():
    older = read_checkpoint(ROOT_DIR / "resources/policies/alma_recover/in_training/corrected_fresh/resumed3300/"
                            "model_3500.pt", expected_task="alma_recover")
    assert "fade_gate" not in older["infos"]["env_cfg"]["curriculum"]
    assert env_cfg_from_checkpoint("alma_recover", older["infos"]).curriculum.fade_gate.min_final_base_height == 0.0
    assert make_cfgs("alma_recover")[0].curriculum.fade_gate.min_final_base_height == 0.5  # today's default


def test_a_checkpoint_older_than_its_saved_seed_resumes_with_the_tasks_or_the_named_seed_and_says_so(capsys):
    older = read_checkpoint(ROOT_DIR / "resources/policies/alma_recover/in_training/gate_fresh_seed2/resumed2100/"
                            "model_4100.pt", expected_task="alma_recover")
    parser = base_parser("")
    _, task_seed = resolve_cfgs(parser.parse_args(["--task=alma_recover"]), older)
    assert task_seed.seed == 1 and "predates its saved seed" in capsys.readouterr().out
    _, named = resolve_cfgs(parser.parse_args(["--task=alma_recover", "--seed", "2"]), older)
    assert named.seed == 2 and "predates" not in capsys.readouterr().out


def test_the_default_fade_gate_replayed_holds_the_run_that_lay_and_not_the_runs_that_stood_up(capsys):
    from benchmarks import fade_gate_replay

    runs = ROOT_DIR / "resources/policies/alma_recover/in_training"
    lay = fade_gate_replay.main(["--run", str(runs / "corrected_fresh"), str(runs / "corrected_fresh/resumed500")])
    # one iteration at its arming (the mean about 0.5 m), then near the first fade's end
    assert lay["armed_at"] == 505 and [first for first, _ in lay["spans"]] == [506, 2428]
    stood = fade_gate_replay.main(["--run", str(runs / "turns_fresh"), str(runs / "turns_fresh/resumed3100")])
    assert stood["armed_at"] is not None and stood["spans"] == []
    assert "armed at iteration 414" in capsys.readouterr().out


def test_a_resume_trains_on_with_the_checkpoints_configs_and_its_overrides_not_todays_defaults(tmp_path):
    args = ["--task=alma_recover", "--logs_dir", str(tmp_path), "--seed", "3",
            *[a for o in SHORT for a in ("--override", o)]]
    run = train.main([*args, "--max_iterations", "1", "--override", "env.control.turning_joints=[]",
                      "--override", "train.algorithm.desired_kl=0.05"])
    # resumed with SHORT alone: the turns stay off and the KL target stays, though today's defaults differ
    resumed = train.main(["--task=alma_recover", "--logs_dir", str(tmp_path), "--max_iterations", "1", "--resume",
                          "--load_run", run.split("/")[-1], "--override", "env.rewards.scales.base_height=123.0"])
    env = yaml.safe_load(Path(resumed, "env.yaml").read_text())
    train_cfg = yaml.safe_load(Path(resumed, "train.yaml").read_text())
    assert env["control"]["turning_joints"] == [] and train_cfg["algorithm"]["desired_kl"] == 0.05
    assert env["env"]["num_envs"] == 16 and train_cfg["runner"]["num_steps_per_env"] == 20
    assert train_cfg["seed"] == 3  # the run's, held by the checkpoint, not the task's default
    assert env["rewards"]["scales"]["base_height"] == 123.0  # an override on the resume changes the run on purpose


def test_in_training_evaluation_scores_mean_actions_on_fixed_falls():
    env_cfg, _ = make_cfgs("alma_recover", [o for o in SHORT if o.startswith("env.")])
    evaluate = make_evaluator("alma_recover", env_cfg, episodes=8, device="cpu")
    runner = _runner(SHORT)
    policy = runner.alg.get_policy()
    first = evaluate(policy)
    assert set(first) == {"success_rate", "final_base_height", "return"}
    assert 0.0 < first["final_base_height"] < 1.0
    # the same falls again, and the action noise does not enter: a wider std gives the same figures
    with torch.no_grad():
        policy.distribution.std_param.fill_(5.0)
    assert evaluate(policy) == first


def test_learning_curve_of_a_run_with_evaluations(tmp_path):
    overrides = [o for o in SHORT if "eval_episodes" not in o] + ["train.runner.eval_episodes=4",
                                                                  "train.runner.save_interval=1"]
    run = train.main(["--task=alma_recover", "--logs_dir", str(tmp_path), "--max_iterations", "2",
                      *[a for o in overrides for a in ("--override", o)]])
    out = learning_curve.main(["--run", str(run), "--out", str(tmp_path / "curve")])
    rows = (out / "learning_curve.csv").read_text().splitlines()
    assert rows[0] == "iteration,env_steps,hours,success_rate,final_base_height,return"
    assert [r.split(",")[:2] for r in rows[1:]] == [["0", str(16 * 20)], ["1", str(2 * 16 * 20)]]
    assert (out / "learning_curve.png").stat().st_size > 10_000
    # a resumed run chains on: its iteration follows, its hours add to the first run's, its env steps too, at its
    # own batch size (here twice the envs)
    resumed = train.main(["--task=alma_recover", "--logs_dir", str(tmp_path), "--max_iterations", "2", "--resume",
                          "--checkpoint", f"{run}/model_1.pt", *[a for o in overrides for a in ("--override", o)],
                          "--num_envs", "32"])
    chained = learning_curve.read_curve([Path(run), Path(resumed)])
    assert [r["iteration"] for r in chained] == [0, 1, 2, 3]
    assert [r["env_steps"] for r in chained[2:]] == [2 * 16 * 20 + 32 * 20, 2 * 16 * 20 + 2 * 32 * 20]
    assert chained[2]["hours"] > chained[1]["hours"] > 0.0
    # a fork from the first checkpoint: its own iteration 1 replaces the first run's, and the first run's 2 is gone
    fork = train.main(["--task=alma_recover", "--logs_dir", str(tmp_path), "--max_iterations", "1", "--resume",
                       "--checkpoint", f"{run}/model_0.pt", *[a for o in overrides for a in ("--override", o)]])
    forked = learning_curve.read_curve([Path(run), Path(resumed), Path(fork)])
    assert [r["iteration"] for r in forked] == [0, 1]
    assert forked[1]["hours"] > forked[0]["hours"] and forked[1]["hours"] != chained[1]["hours"]


def test_the_best_scored_checkpoint_is_kept_as_model_best_and_its_record_resumes(tmp_path):
    overrides = [o for o in SHORT if "eval_episodes" not in o] + ["train.runner.eval_episodes=4",
                                                                  "train.runner.save_interval=1"]
    run = Path(train.main(["--task=alma_recover", "--logs_dir", str(tmp_path), "--max_iterations", "3",
                           *[a for o in overrides for a in ("--override", o)]]))
    scored = {r["iteration"]: (r["success_rate"], r["return"]) for r in learning_curve.read_curve([run])}
    assert sorted(scored) == [0, 1, 2]
    expected = min(i for i in scored if scored[i] == max(scored.values()))  # a tie keeps the earlier
    best = runs.find_checkpoint(run, runs.checkpoint_arg("best"))
    assert best == run / BEST_CHECKPOINT
    assert best.read_bytes() == (run / f"model_{expected}.pt").read_bytes()
    last = torch.load(run / "model_2.pt", weights_only=False)["infos"]["best_eval"]
    assert last["iteration"] == expected and last["checkpoint"] == str(run / f"model_{expected}.pt")
    assert best_checkpoint_replay.replay([run])[0]["iteration"] == expected  # the replay on older runs: the same rule
    # the record travels: a resume from model_2 knows the best so far
    runner = _runner(overrides)
    runner.load(str(run / "model_2.pt"))
    assert runner.best_eval == last
    # higher success wins whatever the return; at equal success the higher return does
    assert is_better({"success_rate": 0.6, "return": 1.0}, {"success_rate": 0.5, "return": 9.0})
    assert not is_better({"success_rate": 0.5, "return": 1.0}, {"success_rate": 0.5, "return": 2.0})
    with pytest.raises(CheckpointError, match="eval_episodes"):
        runs.find_checkpoint(run.parent, "best")
