"""Task registry, config classes and command-line overrides."""

import pytest

import legged_fall.tasks  # noqa: F401
from legged_fall.configs.alma_recover import AlmaRecoverCfg
from legged_fall.configs.base_config import ConfigKeyError, to_dict, update_from_dict
from legged_fall.configs.variants import AlmaRecoverArmTuckedCfg, AlmaRestCfg
from legged_fall.registry import UnknownTaskError, get_task, make_cfgs, task_names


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
