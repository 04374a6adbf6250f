actor:
  activation: elu
  class_name: MLPModel
  distribution_cfg:
    class_name: GaussianDistribution
    init_std: 0.5
    std_type: scalar
  hidden_dims:
  - 512
  - 256
  - 128
  obs_normalization: true
algorithm:
  action_std_cap:
    max: 0.7
    from_iteration: 0
  class_name: rsl_rl_ext.ppo:FallPPO
  clip_param: 0.2
  critic_learning_rate: 0.001
  desired_kl: 0.02
  entropy_coef: 0.001
  gamma: 0.995
  lam: 0.98
  learning_rate: 5.0e-05
  mask_disabled_actions: false
  max_grad_norm: 1.0
  num_learning_epochs: 5
  num_mini_batches: 4
  schedule: fixed
  stillness_loss: null
  symmetry_cfg:
    use_data_augmentation: true
    use_mirror_loss: false
    mirror_loss_coeff: 0.0
    data_augmentation_func: legged_fall.envs.symmetry:mirror_batch
  use_clipped_value_loss: false
  value_loss_coef: 1.0
critic:
  activation: elu
  class_name: MLPModel
  hidden_dims:
  - 512
  - 256
  - 128
  obs_normalization: true
runner:
  eval_episodes: 128
  experiment_name: alma_recover
  logger: tensorboard
  max_iterations: 600
  num_steps_per_env: 48
  obs_groups:
    actor:
    - policy
    critic:
    - state
    - privileged
    - mdp
  run_name: wide512_6000_resumed6700_lr5e-5
  save_interval: 100
  stages:
  - after_iteration: 3700
    set:
      env.env.num_envs: 512
      train.algorithm.schedule: fixed
      train.algorithm.learning_rate: 0.0001
  - after_iteration: 4100
    set:
      env.curriculum.late_falls.share: 0.5
seed: 1
