actuators:
  arm:
    delay_steps_range:
    - 0
    - 3
    friction_range:
    - 0.0
    - 0.5
    kd: 5.0
    kp: 60.0
    model: delayed_friction_pd
    torque_limit: 40.0
    velocity_limit: 4.0
  legs:
    joint_friction: 0.3
    kd: 2.0
    kp: 80.0
    model: actuator_net
    network_path: resources/actuator_nets/anydrive_sea_net.pt
    stall_torque: 120.0
    torque_limit: 80.0
    velocity_limit: 7.5
baselines:
  damp:
    arm_kd: 5.0
    leg_kd: 5.0
  freeze:
    arm_kd: 5.0
    arm_kp: 60.0
    leg_kd: 2.0
    leg_kp: 80.0
  leg_actuator_model: sea
control:
  action_scale: 0.5
  actuated_joints: all
  clip_actions: 10.0
  turn_hysteresis: 0.5
  turning_joints:
  - .*_HFE
  - .*_KFE
curriculum:
  assist_force: 0.0
  damage_ramp:
    scales: {}
    start: 0
    until: 0
  dense_task_weight: 1.0
  fade_gate:
    episodes: 1000
    min_final_base_height: 0.5
  fade_start: 0
  hard_falls:
    capacity: 1024
    rose_after_s: 3.5
    share: 0.0
  late_falls:
    from_s: 0.75
    share: 0.5
  light_penalties:
    terms:
    - joint_velocity
    - action_rate
    until: 192000
    weight: 0.1
  righting_torque: 600.0
  standing_fraction: 0.5
  standup_fade:
    assist_force: 0.5
    dense_task_weight: 0.0
    righting_torque: 300.0
    standing_fraction: 0.0
    start: 0
    steps: 0
  steps: 120000
domain_rand:
  added_base_mass_range:
  - -5.0
  - 5.0
  friction_range:
  - 0.5
  - 1.25
env:
  episode_length_s: 6.0
  num_actions: 18
  num_envs: 1024
init_state:
  actuators_disabled_s:
  - 0.04
  - 1.5
  base_ang_vel_range:
  - -2.0
  - 2.0
  base_height_range:
  - 0.35
  - 0.85
  base_lin_vel_range:
  - -1.0
  - 1.0
  joint_pos_noise: 0.6
  joint_vel_range:
  - -2.0
  - 2.0
  max_self_penetration: 0.005
  pitch_range:
  - -1.5707963267948966
  - 1.5707963267948966
  roll_range:
  - -3.141592653589793
  - 3.141592653589793
  sampler: legged_fall.envs.resets:sample_fall_states
  yaw_range:
  - -3.141592653589793
  - 3.141592653589793
observations:
  clip: 100.0
  noise:
    base_ang_vel: 0.2
    enabled: true
    joint_pos: 0.01
    joint_vel: 1.5
    projected_gravity: 0.05
rewards:
  base_acc_cap: 50.0
  base_acc_threshold: 3.0
  joint_force_cap: 5000.0
  joint_force_threshold: 1000.0
  return_scale: 0.01
  scales:
    action_rate: -0.03
    base_acceleration: 0.0
    base_height: 600.0
    base_orientation: 120.0
    body_collision: -0.2
    body_yank: -0.05
    joint_acceleration: -1.0e-08
    joint_internal_force: 0.0
    joint_stillness: 0.0
    joint_velocity: -0.005
    momentum_change: -0.005
    stand_joint_position: 350.0
    stop_pressing: 0.0
    torques: -4.0e-07
  sigma_base_height: 0.04
  sigma_joint_pos: 0.1
  sigma_joint_vel: 1.0
  stop_pressing_joints:
  - .*_HAA
  target_base_height: 0.5
  target_pose: stand
  task_window_s: 2.0
  task_window_terms:
  - stand_joint_position
  - base_height
  - base_orientation
  - joint_stillness
  terms_class: legged_fall.envs.rewards:RecoveryRewards
  upright_gated_terms: []
robot: alma
sim:
  decimation: 2
  dt: 0.005
  max_joint_vel: 100.0
  nthread: 0
success:
  criterion: legged_fall.envs.success:holds_still
  max_base_height: null
  max_base_tilt: null
  max_joint_speed: 0.01
  min_base_height: 0.5
