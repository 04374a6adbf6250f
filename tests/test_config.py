"""Task registry, config classes and command-line overrides."""

import pytest

import legged_fall.tasks  # noqa: F401
from legged_fall.configs.alma_recover import AlmaRecoverCfg
from legged_fall.configs.base_config import ConfigDefinitionError, ConfigKeyError, to_dict, update_from_dict
from legged_fall.configs.variants import AlmaRecoverArmTuckedCfg, AlmaRestCfg
from legged_fall.registry import UnknownTaskError, get_task, make_cfgs, task_names
from legged_fall.scripts import train


def test_registry_has_the_tasks():
    assert {"alma_recover", "alma_recover_arm_tucked", "alma_rest", "alma_self_right",
            "alma_recover_obs1", "alma_recover_obs3", "alma_recover_obs4"} <= set(task_names())
    assert get_task("alma_recover").env_cfg_class is AlmaRecoverCfg


def test_unknown_task_lists_the_registered_ones():
    with pytest.raises(UnknownTaskError) as err:
        get_task("alma_recovr")
    message = str(err.value)
    assert "alma_recovr" in message and "Did you mean alma_recover" in message
    assert "alma_self_right" in message


def test_overrides_set_fields_of_both_configs():
    env_cfg, train_cfg = make_cfgs("alma_recover", ["env.rewards.scales.base_height=300",
                                                    "env.init_state.base_height_range=[0.4, 0.6]",
                                                    "train.algorithm.gamma=0.99",
                                                    "train.runner.obs_groups.actor=[policy, episode_progress]"])
    assert env_cfg.rewards.scales.base_height == 300
    assert env_cfg.init_state.base_height_range == [0.4, 0.6]
    assert train_cfg.algorithm.gamma == 0.99
    assert train_cfg.runner.obs_groups["actor"] == ["policy", "episode_progress"]
    assert AlmaRecoverCfg().rewards.scales.base_height == 600  # defaults untouched


def test_overrides_read_numbers_and_none_as_python_writes_them():
    env_cfg, train_cfg = make_cfgs("alma_recover", ["train.algorithm.learning_rate=1e-5",
                                                    "train.algorithm.symmetry_cfg=None",
                                                    "env.init_state.actuators_disabled_s=[4e-2, 1]",
                                                    "train.runner.run_name=run1"])
    assert train_cfg.algorithm.learning_rate == 1e-5
    assert train_cfg.algorithm.symmetry_cfg is None
    assert env_cfg.init_state.actuators_disabled_s == [0.04, 1]
    assert train_cfg.runner.run_name == "run1"


def test_unknown_override_key_names_the_closest_valid_ones():
    with pytest.raises(ConfigKeyError) as err:
        make_cfgs("alma_recover", ["env.rewards.scales.base_hieght=300"])
    assert "env.rewards.scales.base_hieght" in str(err.value)
    assert "env.rewards.scales.base_height" in str(err.value)
    with pytest.raises(ConfigKeyError, match="must start with one of"):
        make_cfgs("alma_recover", ["rewards.scales.base_height=3"])
    with pytest.raises(ConfigKeyError, match="is a config section"):
        make_cfgs("alma_recover", ["env.rewards.scales=3"])
    with pytest.raises(ValueError, match="section.field=value"):
        make_cfgs("alma_recover", ["env.rewards.scales.base_height"])


def test_variants_are_subclasses_that_override_fields():
    tucked = AlmaRecoverArmTuckedCfg()
    assert tucked.control.actuated_joints == "legs"
    assert tucked.rewards.scales.base_height == 600
    rest = AlmaRestCfg()
    assert rest.rewards.scales.base_height == 0.0 and rest.rewards.target_pose == "rest"
    assert rest.rewards.scales.stand_joint_position == 350.0


def test_configs_round_trip_through_dicts():
    cfg = AlmaRecoverCfg()
    cfg.rewards.scales.torques = -1.0
    fresh = AlmaRecoverCfg()
    update_from_dict(fresh, to_dict(cfg))
    assert to_dict(fresh) == to_dict(cfg)
    with pytest.raises(ConfigKeyError, match="env.rewards.nonsense"):
        update_from_dict(fresh, {"rewards": {"nonsense": 1}}, root="env.")


def test_a_misspelt_field_in_a_subclass_fails_at_definition_with_the_closest_name():
    with pytest.raises(ConfigDefinitionError, match=r"target_base_hight is not a field.*mean target_base_height"):
        class Typo(AlmaRecoverCfg):
            class rewards(AlmaRecoverCfg.rewards):
                target_base_hight = 0.3


def test_a_section_without_its_base_fails_at_definition():
    with pytest.raises(ConfigDefinitionError, match=r"class rewards\(AlmaRecoverCfg.rewards\)"):
        class Orphan(AlmaRecoverCfg):
            class rewards:
                target_base_height = 0.3


def test_reward_scales_are_open_to_new_terms():
    class NewTerm(AlmaRecoverCfg):
        class rewards(AlmaRecoverCfg.rewards):
            class scales(AlmaRecoverCfg.rewards.scales):
                sitting = 1.0

    assert to_dict(NewTerm())["rewards"]["scales"]["sitting"] == 1.0


@pytest.mark.parametrize("task", task_names())
def test_every_registered_task_builds_steps_and_trains_one_iteration(task, tmp_path):
    run = train.main([f"--task={task}", "--max_iterations", "1", "--logs_dir", str(tmp_path), "--num_envs", "4",
                      "--override", "env.sim.nthread=1", "--override", "train.runner.num_steps_per_env=4",
                      "--override", "train.runner.eval_episodes=0"])
    assert list(tmp_path.glob(f"*/{run.split('/')[-1]}/model_0.pt"))
