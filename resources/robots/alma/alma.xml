<!--
  ALMA: ANYmal C quadruped with a 6-DoF DynaArm-class arm, written for legged_fall from
  shared/robot_facts.md (link offsets, masses, COMs and inertias as listed there).

  Choices where the facts leave room:
  - Arm mount: arm-base frame at (0, 0, 0.17) in the base frame, on top of the base near its
    centre (the facts sheet's inferred mount). The lidar bump sits behind it, at x = -0.33.
  - Total mass: 61.3 kg (52.13 kg ANYmal C + 9.16 kg arm, every published link mass kept).
    The paper says "approximately 58 kg"; we keep the published links rather than thin some of
    them arbitrarily, and the +-5 kg base-mass randomisation spans the difference.
  - Armature (reflected rotor inertia at the joint): 0.01 kg m^2 on the leg joints (behind the
    series spring most rotor inertia is decoupled) and 0.03 kg m^2 on the arm joints. The arm
    value also keeps an explicit 200 Hz joint PD (Kd 5) stable on the 0.1 kg wrist link, whose
    own inertia about its axis is 1e-4 kg m^2.
  - HFE and KFE stop at +-3 pi, the facts sheet's mechanical range: limp legs thrown in a fall wound
    knees past it in 24 of 512 falls (to 19 rad) without the stop.
  - EL_FLE stops at 3.0 rad, not the facts sheet's pi: folded past about 3.1 the wrist capsule rests on the
    shoulder cylinder (their radii, 0.095 m together, exceed the forearm's 0.092 m offset), and an elbow drive
    pressing it there lets MuJoCo's soft friction creep the shoulder at 0.01-0.02 rad/s, above the success
    test's limit; at 3.0 the links stay 2-5 cm apart. A checkpoint trained with the stop at pi succeeds on
    0.623 of 512 falls, on 0.896 with the stop (and the tuck) at 3.0, not retrained
    (resources/policies/alma_recover/in_training/elbowstop_fresh/README.md).

  Collision geometry: primitives that follow the real envelope (base box with rounded sides,
  end faces to x = +-0.525, lidar bump to z = 0.19, HAA/HFE/KFE drive cylinders r 0.05 x 0.14,
  thigh boxes, shank rods r 0.0175, foot spheres r 0.03, a capsule or cylinder per arm link).
  Collision groups (contype / conaffinity bits: 1 ground, 2 legs, 4 base, 8 arm): the ground
  touches everything; legs touch legs, base and arm; base touches legs and arm; arm touches all.
  Parent-child pairs are filtered by MuJoCo.

  Contact and solver settings live in scene.xml, with what they cost; the links' own contact impedance here.

  Actuators: torque passthrough (motor, gear 1) on all 18 joints; the actuator models in
  legged_fall/actuators compute the torque, MuJoCo applies it. ctrlrange is the drive's peak
  torque (80 Nm legs, 40 Nm arm); the torque-speed envelope is applied by the actuator models.
-->
<mujoco model="alma">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>

  <default>
    <joint damping="0" frictionloss="0"/>
    <!-- Link-on-link contacts are rigid and overdamped (solimp 0.99-0.999, solref 0.02 s at damping ratio 4;
         MuJoCo's default 0.9-0.95 at ratio 1): with the default a tucked arm pressed on the robot by its PD
         slips at 0.01-0.02 rad/s, the success test's limit. Rigid at ratio 1 some pressed poses chatter at up to
         1.4 rad/s and drops blow up; at ratio 2 an arm kicked against itself, with its joints' dry friction,
         chatters at 0.05-0.15 rad/s (tests/test_closed_loop.py). Robot-ground contacts take the ground's default
         parameters (its priority, scene.xml). -->
    <geom contype="0" conaffinity="0" condim="3" friction="1.0 0.005 0.0001" solimp="0.99 0.999 0.001 0.5 2"
          solref="0.02 4" rgba="0.75 0.75 0.75 1"/>
    <default class="leg">
      <geom contype="2" conaffinity="15" rgba="0.85 0.3 0.1 1"/>
      <default class="foot">
        <geom type="sphere" size="0.03" rgba="0.1 0.1 0.1 1"/>
      </default>
    </default>
    <default class="base">
      <geom contype="4" conaffinity="11" rgba="0.85 0.3 0.1 1"/>
    </default>
    <default class="arm">
      <geom contype="8" conaffinity="15" rgba="0.2 0.2 0.2 1"/>
      <joint armature="0.03"/>
    </default>
    <default class="haa">
      <joint axis="1 0 0" armature="0.01"/>
    </default>
    <default class="hfe_kfe">
      <joint axis="0 1 0" armature="0.01" range="-9.42478 9.42478"/>
    </default>
    <default class="leg_motor">
      <motor gear="1" ctrlrange="-80 80"/>
    </default>
    <default class="arm_motor">
      <motor gear="1" ctrlrange="-40 40"/>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0.6">
      <freejoint name="root"/>
      <inertial pos="-0.0178 -0.0002 0.0085" mass="26.37" diaginertia="0.2167 1.7852 1.8337"/>
      <site name="imu"/>
      <geom name="base_box" class="base" type="box" size="0.29 0.07 0.09"/>
      <geom name="base_side_left" class="base" type="cylinder" size="0.09" fromto="-0.29 0.07 0 0.29 0.07 0"/>
      <geom name="base_side_right" class="base" type="cylinder" size="0.09" fromto="-0.29 -0.07 0 0.29 -0.07 0"/>
      <geom name="base_face_front" class="base" type="box" size="0.1175 0.05 0.07" pos="0.4075 0 0"/>
      <geom name="base_face_hind" class="base" type="box" size="0.1175 0.05 0.07" pos="-0.4075 0 0"/>
      <geom name="LF_HAA_drive" class="base" type="cylinder" size="0.05" fromto="0.23 0.104 0 0.37 0.104 0"/>
      <geom name="RF_HAA_drive" class="base" type="cylinder" size="0.05" fromto="0.23 -0.104 0 0.37 -0.104 0"/>
      <geom name="LH_HAA_drive" class="base" type="cylinder" size="0.05" fromto="-0.23 0.104 0 -0.37 0.104 0"/>
      <geom name="RH_HAA_drive" class="base" type="cylinder" size="0.05" fromto="-0.23 -0.104 0 -0.37 -0.104 0"/>
      <geom name="lidar" class="base" type="cylinder" size="0.05 0.05" pos="-0.33 0 0.14"/>
      <body name="LF_hip" pos="0.2999 0.104 0">
        <inertial pos="0.0567 0.0174 -0.0005" mass="2.781" diaginertia="0.0033 0.00494 0.00583"/>
        <joint name="LF_HAA" class="haa" range="-0.72 0.49"/>
        <site name="LF_HAA"/>
        <geom name="LF_HFE_drive" class="leg" type="cylinder" size="0.05" fromto="0.0599 0.0138 0 0.0599 0.1538 0"/>
        <body name="LF_thigh" pos="0.0599 0.08381 0">
          <inertial pos="0 0.0308 -0.2457" mass="3.071" diaginertia="0.0299 0.0296 0.00486"/>
          <joint name="LF_HFE" class="hfe_kfe"/>
          <site name="LF_HFE"/>
          <geom name="LF_thigh" class="leg" type="box" size="0.0375 0.03 0.1415" pos="0 0.06 -0.1415"/>
          <geom name="LF_KFE_drive" class="leg" type="cylinder" size="0.05" fromto="0 0.0303 -0.285 0 0.1703 -0.285"/>
          <body name="LF_shank" pos="0 0.1003 -0.285">
            <inertial pos="0.0613 0.0055 -0.0807" mass="0.588" diaginertia="0.00881 0.01016 0.00155"/>
            <joint name="LF_KFE" class="hfe_kfe"/>
            <site name="LF_KFE"/>
            <geom name="LF_shank" class="leg" type="capsule" size="0.0175" fromto="0.012 0.0018 -0.03 0.0795 0.0118 -0.285"/>
            <geom name="LF_foot" class="foot" pos="0.08795 0.01305 -0.31547"/>
            <site name="LF_foot" pos="0.08795 0.01305 -0.34547"/>
          </body>
        </body>
      </body>
      <body name="RF_hip" pos="0.2999 -0.104 0">
        <inertial pos="0.0567 -0.0174 -0.0005" mass="2.781" diaginertia="0.0033 0.00494 0.00583"/>
        <joint name="RF_HAA" class="haa" range="-0.49 0.72"/>
        <site name="RF_HAA"/>
        <geom name="RF_HFE_drive" class="leg" type="cylinder" size="0.05" fromto="0.0599 -0.0138 0 0.0599 -0.1538 0"/>
        <body name="RF_thigh" pos="0.0599 -0.08381 0">
          <inertial pos="0 -0.0308 -0.2457" mass="3.071" diaginertia="0.0299 0.0296 0.00486"/>
          <joint name="RF_HFE" class="hfe_kfe"/>
          <site name="RF_HFE"/>
          <geom name="RF_thigh" class="leg" type="box" size="0.0375 0.03 0.1415" pos="0 -0.06 -0.1415"/>
          <geom name="RF_KFE_drive" class="leg" type="cylinder" size="0.05" fromto="0 -0.0303 -0.285 0 -0.1703 -0.285"/>
          <body name="RF_shank" pos="0 -0.1003 -0.285">
            <inertial pos="0.0613 -0.0055 -0.0807" mass="0.588" diaginertia="0.00881 0.01016 0.00155"/>
            <joint name="RF_KFE" class="hfe_kfe"/>
            <site name="RF_KFE"/>
            <geom name="RF_shank" class="leg" type="capsule" size="0.0175" fromto="0.012 -0.0018 -0.03 0.0795 -0.0118 -0.285"/>
            <geom name="RF_foot" class="foot" pos="0.08795 -0.01305 -0.31547"/>
            <site name="RF_foot" pos="0.08795 -0.01305 -0.34547"/>
          </body>
        </body>
      </body>
      <body name="LH_hip" pos="-0.2999 0.104 0">
        <inertial pos="-0.0567 0.0174 -0.0005" mass="2.781" diaginertia="0.0033 0.00494 0.00583"/>
        <joint name="LH_HAA" class="haa" range="-0.72 0.49"/>
        <site name="LH_HAA"/>
        <geom name="LH_HFE_drive" class="leg" type="cylinder" size="0.05" fromto="-0.0599 0.0138 0 -0.0599 0.1538 0"/>
        <body name="LH_thigh" pos="-0.0599 0.08381 0">
          <inertial pos="0 0.0308 -0.2457" mass="3.071" diaginertia="0.0299 0.0296 0.00486"/>
          <joint name="LH_HFE" class="hfe_kfe"/>
          <site name="LH_HFE"/>
          <geom name="LH_thigh" class="leg" type="box" size="0.0375 0.03 0.1415" pos="0 0.06 -0.1415"/>
          <geom name="LH_KFE_drive" class="leg" type="cylinder" size="0.05" fromto="0 0.0303 -0.285 0 0.1703 -0.285"/>
          <body name="LH_shank" pos="0 0.1003 -0.285">
            <inertial pos="-0.0613 0.0055 -0.0807" mass="0.588" diaginertia="0.00881 0.01016 0.00155"/>
            <joint name="LH_KFE" class="hfe_kfe"/>
            <site name="LH_KFE"/>
            <geom name="LH_shank" class="leg" type="capsule" size="0.0175" fromto="-0.012 0.0018 -0.03 -0.0795 0.0118 -0.285"/>
            <geom name="LH_foot" class="foot" pos="-0.08795 0.01305 -0.31547"/>
            <site name="LH_foot" pos="-0.08795 0.01305 -0.34547"/>
          </body>
        </body>
      </body>
      <body name="RH_hip" pos="-0.2999 -0.104 0">
        <inertial pos="-0.0567 -0.0174 -0.0005" mass="2.781" diaginertia="0.0033 0.00494 0.00583"/>
        <joint name="RH_HAA" class="haa" range="-0.49 0.72"/>
        <site name="RH_HAA"/>
        <geom name="RH_HFE_drive" class="leg" type="cylinder" size="0.05" fromto="-0.0599 -0.0138 0 -0.0599 -0.1538 0"/>
        <body name="RH_thigh" pos="-0.0599 -0.08381 0">
          <inertial pos="0 -0.0308 -0.2457" mass="3.071" diaginertia="0.0299 0.0296 0.00486"/>
          <joint name="RH_HFE" class="hfe_kfe"/>
          <site name="RH_HFE"/>
          <geom name="RH_thigh" class="leg" type="box" size="0.0375 0.03 0.1415" pos="0 -0.06 -0.1415"/>
          <geom name="RH_KFE_drive" class="leg" type="cylinder" size="0.05" fromto="0 -0.0303 -0.285 0 -0.1703 -0.285"/>
          <body name="RH_shank" pos="0 -0.1003 -0.285">
            <inertial pos="-0.0613 -0.0055 -0.0807" mass="0.588" diaginertia="0.00881 0.01016 0.00155"/>
            <joint name="RH_KFE" class="hfe_kfe"/>
            <site name="RH_KFE"/>
            <geom name="RH_shank" class="leg" type="capsule" size="0.0175" fromto="-0.012 -0.0018 -0.03 -0.0795 -0.0118 -0.285"/>
            <geom name="RH_foot" class="foot" pos="-0.08795 -0.01305 -0.31547"/>
            <site name="RH_foot" pos="-0.08795 -0.01305 -0.34547"/>
          </body>
        </body>
      </body>

      <body name="arm_base" pos="0 0 0.17">
        <inertial pos="0 -0.0003 -0.0367" mass="1.894" diaginertia="0.00277 0.0029 0.00314"/>
        <geom name="arm_base" class="arm" type="cylinder" size="0.06" fromto="0 0 -0.08 0 0 0.02"/>
        <body name="shoulder" pos="0 0 0.06">
          <inertial pos="0 0 -0.0017" mass="2.644" diaginertia="0.0103 0.003 0.0101"/>
          <joint name="SH_ROT" class="arm" axis="0 0 1" range="-4.712 4.712"/>
          <site name="SH_ROT"/>
          <geom name="shoulder" class="arm" type="cylinder" size="0.055 0.04"/>
          <body name="upper_arm" euler="1.5707963 -1.5707963 0">
            <inertial pos="0.2111 0 -0.0003" mass="1.394" diaginertia="0.00116 0.0461 0.0463"/>
            <joint name="SH_FLE" class="arm" axis="0 0 -1" range="-1.871 1.871"/>
            <site name="SH_FLE"/>
            <geom name="upper_arm" class="arm" type="capsule" size="0.04" fromto="0.07 0 0 0.37 0 0"/>
            <body name="elbow" pos="0.412 0 0" euler="3.1415927 0 0">
              <inertial pos="0.0068 -0.0848 -0.0006" mass="1.1" diaginertia="0.00138 0.00072 0.00113"/>
              <joint name="EL_FLE" class="arm" axis="0 0 1" range="-0.05 3.0"/>
              <site name="EL_FLE"/>
              <geom name="elbow" class="arm" type="capsule" size="0.045" fromto="0 0 0 0.03 -0.07 0"/>
              <body name="forearm" pos="0.0325 -0.092 0" euler="1.5707963 0 1.5707963">
                <inertial pos="0 0 0.2143" mass="0.342" diaginertia="0.007 0.007 0.0064"/>
                <joint name="FA_ROT" class="arm" axis="0 0 1" range="-4.712 4.712"/>
                <site name="FA_ROT"/>
                <geom name="forearm" class="arm" type="capsule" size="0.035" fromto="0 0 0.06 0 -0.02 0.36"/>
                <body name="wrist" pos="0 -0.03 0.4118" euler="0 -1.5707963 -1.5707963">
                  <inertial pos="0.047 0 0.029" mass="1.69" diaginertia="0.00167 0.00499 0.00521"/>
                  <joint name="WR_FLE" class="arm" axis="0 0 1" range="-1.5707963 1.5707963"/>
                  <site name="WR_FLE"/>
                  <geom name="wrist" class="arm" type="capsule" size="0.04" fromto="0 0 0 0.1 0 0.03"/>
                  <body name="flange" pos="0.12 0 0.03" euler="-1.5707963 0 -1.5707963">
                    <inertial pos="0 0 0.0064" mass="0.1" diaginertia="0.000115 0.000115 0.000115"/>
                    <joint name="WR_ROT" class="arm" axis="0 0 1" range="-4.712 4.712"/>
                    <site name="WR_ROT"/>
                    <geom name="flange" class="arm" type="cylinder" size="0.035" fromto="0 0 0 0 0 0.05"/>
                    <site name="end_effector" pos="0 0 0.05"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="LF_HAA" joint="LF_HAA" class="leg_motor"/>
    <motor name="LF_HFE" joint="LF_HFE" class="leg_motor"/>
    <motor name="LF_KFE" joint="LF_KFE" class="leg_motor"/>
    <motor name="RF_HAA" joint="RF_HAA" class="leg_motor"/>
    <motor name="RF_HFE" joint="RF_HFE" class="leg_motor"/>
    <motor name="RF_KFE" joint="RF_KFE" class="leg_motor"/>
    <motor name="LH_HAA" joint="LH_HAA" class="leg_motor"/>
    <motor name="LH_HFE" joint="LH_HFE" class="leg_motor"/>
    <motor name="LH_KFE" joint="LH_KFE" class="leg_motor"/>
    <motor name="RH_HAA" joint="RH_HAA" class="leg_motor"/>
    <motor name="RH_HFE" joint="RH_HFE" class="leg_motor"/>
    <motor name="RH_KFE" joint="RH_KFE" class="leg_motor"/>
    <motor name="SH_ROT" joint="SH_ROT" class="arm_motor"/>
    <motor name="SH_FLE" joint="SH_FLE" class="arm_motor"/>
    <motor name="EL_FLE" joint="EL_FLE" class="arm_motor"/>
    <motor name="FA_ROT" joint="FA_ROT" class="arm_motor"/>
    <motor name="WR_FLE" joint="WR_FLE" class="arm_motor"/>
    <motor name="WR_ROT" joint="WR_ROT" class="arm_motor"/>
  </actuator>
  <contact>
    <!-- the primitive shapes overlap from SH_FLE +-92 deg to its limit, where the real links do not meet -->
    <exclude body1="arm_base" body2="upper_arm"/>
  </contact>
</mujoco>
