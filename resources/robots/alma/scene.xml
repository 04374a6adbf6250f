<!--
  Flat-ground scene for ALMA: physics options, the ground and the light. legged_fall/sim adds
  the measurement sensors through MjSpec.

  Contact and solver options, measured by `python -m benchmarks.contact_options` (N = 1024 limp
  robots lying on the ground after random falls, 2 threads, nothing else running; speed relative to
  the shipped settings in the same run; fidelity from a 0.6 m drop of the same robots: instability
  warnings, deepest ground penetration, median change of the final base height against the shipped
  settings; speeds of repeated runs differ by up to 0.1):
    variant                                  speed   warn  pen mm  dz mm
    shipped                                  1.00      0    57.9    0.0   (29,990 steps/s on this host)
    link-on-link contacts soft (default)     1.03      0    46.5    0.1   a PD-pressed arm slips (alma.xml)
    link-on-link rigid at damping ratio 1    1.01      4   715.3    0.1   drops blow up
    impratio 1                               1.20      0    43.6    2.7   standing feet creep apart:
    impratio 10                              0.98      0    45.5    0.4   under the joint PD (Kp 80, Kd 2)
                                                                          the stance sinks to 0.46 m (1),
                                                                          0.50 m (10), 0.51 m (30) in 2 s
    elliptic cone                            0.89      0    42.2    0.6
    condim 6 everywhere                      0.76      0    90.1    0.1
    Euler integrator                         1.12      0    57.9    0.0   (kept implicitfast: damping-safe)
    CG solver                                0.47    172     1e6    3.5
    no self-collision at all                 1.20      0    46.3    0.9   (kept: arm on legs and base)
    legs do not touch each other             1.11      0    57.9    0.0   (kept: 1.01 in the run before)
    ground solref 0.01 1 instead of 0.02 1   1.05      0    38.6    2.7
    Newton iterations capped at 10           1.08     29   71782    3.6   falls blow up (QACC warnings)
    line-search iterations capped at 5       1.16      0    88.4    0.0
  Shipped: pyramidal cone, condim 3, Newton, 100 iterations, 50 line-search iterations,
  tolerance 1e-8, impratio 30, implicitfast; robot-ground contacts MuJoCo's default solref/solimp
  (the ground's priority), link-on-link contacts rigid and overdamped (alma.xml). The deepest
  penetration is a maximum over 1024 drops at an impact instant; at rest it is below 1 mm.
-->
<mujoco model="alma_scene">
  <include file="alma.xml"/>
  <option timestep="0.005" integrator="implicitfast" cone="pyramidal" solver="Newton"
          iterations="100" ls_iterations="50" tolerance="1e-8" impratio="30">
    <flag energy="disable"/>
  </option>
  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.3 0.4 0.5" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <!-- priority: robot-ground contacts take the ground's parameters (MuJoCo's default, soft), not the rigid
         ones of the robot's link-on-link contacts (alma.xml) -->
    <geom name="ground" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="0" condim="3"
          priority="1" solref="0.02 1" solimp="0.9 0.95 0.001 0.5 2"/>
  </worldbody>
</mujoco>
