<!--
  Flat-ground scene for ALMA: physics options, the ground and the light. legged_fall/sim adds
  the measurement sensors through MjSpec.

  Contact and solver options, measured by `python -m benchmarks.contact_options` (N = 1024 limp
  robots lying on the ground after random falls, 2 threads; speed relative to the shipped
  settings in the same run; fidelity from a 0.6 m drop of the same robots):
    elliptic cone instead of pyramidal   0.80x   (same penetration, final poses within 1 mm)
    condim 6 instead of 3                0.73x
    CG instead of Newton                 0.63x
    Euler instead of implicitfast        1.01x   (kept implicitfast: same cost, damping-safe)
    no self-collision at all             1.28x   (kept: arm on legs and base is part of a fall)
    no leg-leg contacts                  1.01x   (kept: free)
    solref 0.01 instead of 0.02          0.75x   (penetration 39 mm instead of 44 mm)
    Newton iterations capped at 10       0.86x   and a fall diverged (QACC warning)
    impratio 1 or 10 instead of 30       ~1.2x / ~1.1x, but standing feet creep apart: under
                                         the joint PD (Kp 80, Kd 2) the default stance sinks to
                                         0.46 m (impratio 1) or 0.50 m (10) in 2 s; 0.51 m at 30.
  Shipped: pyramidal cone, condim 3, Newton, 100 iterations, 50 line-search iterations,
  tolerance 1e-8, impratio 30, implicitfast, default solref/solimp. The deepest ground
  penetration seen in the 0.6 m drop is 44 mm (an impact instant); at rest it is below 1 mm.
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
