<!--
  Flat-ground scene for ALMA: physics options, the ground and the light. legged_fall/sim adds
  the measurement sensors through MjSpec.

  Contact and solver options, measured by `python -m benchmarks.contact_options` (N = 1024 limp
  robots lying on the ground after random falls, 2 threads; speed relative to the shipped settings
  in the same run; fidelity from a 0.6 m drop of the same robots: instability warnings, deepest
  ground penetration, median change of the final base height against the shipped settings):
    variant                                  speed   warn  pen mm  dz mm
    shipped                                  1.00      0    41.9    0.0   (48,090 steps/s)
    impratio 1                               1.17      0    44.0    2.4   standing feet creep apart:
    impratio 10                              1.07      0    42.0    0.3   under the joint PD (Kp 80, Kd 2)
                                                                          the stance sinks to 0.46 m (1),
                                                                          0.50 m (10), 0.51 m (30) in 2 s
    elliptic cone                            0.76      0    42.5    0.4
    condim 6 everywhere                      0.66      0    48.7    0.1
    Euler integrator                         1.03      0    41.9    0.0   (kept implicitfast: damping-safe)
    CG solver                                0.40      0   126.4    0.5
    no self-collision at all                 1.20      0    49.5    0.4   (kept: arm on legs and base)
    legs do not touch each other             1.01      0    41.9    0.0   (kept: free)
    solref 0.01 1 instead of 0.02 1          1.02      0    42.0    2.4
    Newton iterations capped at 10           1.02      1   11344    0.2   a fall blew up (QACC warning)
    line-search iterations capped at 5       1.00      0    41.9    0.0
  Shipped: pyramidal cone, condim 3, Newton, 100 iterations, 50 line-search iterations,
  tolerance 1e-8, impratio 30, implicitfast, default solref/solimp. The 42 mm is the deepest
  penetration at an impact instant of a 0.6 m drop; at rest it is below 1 mm.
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
    <geom name="ground" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="0" condim="3"/>
  </worldbody>
</mujoco>
