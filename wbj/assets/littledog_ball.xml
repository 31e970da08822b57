<!-- LittleDog, written by derivations/mjcf.py from wbj/model.py, wbj/sim/config.py and
     wbj/sim/mujoco_params.py. Do not edit: run `python -m derivations` instead.
     SI units; body frame x forward, y left, z up. -->
<mujoco model="littledog_ball">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 0 -9.81" integrator="implicitfast" cone="elliptic" impratio="10" iterations="100" tolerance="1e-10"/>
  <default>
    <default class="contact">
      <geom condim="3" friction="1 0 0" solref="-7265.933153414989 -145.31866306829977" solimp="0.9 0.9 0.001 0.5 2"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>
  <asset>
    <material name="body" rgba="0.55 0.55 0.6 1"/>
    <material name="leg" rgba="0.25 0.25 0.28 1"/>
    <material name="foot" rgba="0.1 0.1 0.1 1"/>
    <material name="ground" rgba="0.62 0.72 0.55 1"/>
  </asset>
  <worldbody>
    <geom name="ground" class="contact" type="plane" size="0 0 1" material="ground" contype="1" conaffinity="2"/>
    <body name="body" pos="0 0 0.2">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="1.8" diaginertia="0.001625 0.009178 0.008794"/>
      <geom name="body" class="contact" type="box" size="0.12 0.04 0.025" material="body" contype="2" conaffinity="3"/>
      <body name="FL_hip" pos="0.101 0.03625 0">
        <joint name="FL_hip_roll" axis="1 0 0" range="-0.6 0.6"/>
        <inertial pos="0 0.0029 0" mass="0.0623" diaginertia="4e-06 1.5e-05 1.5e-05"/>
        <body name="FL_upper_leg" pos="0 0.0236 0">
          <joint name="FL_hip_pitch" axis="0 1 0" range="-3.5 2.4"/>
          <inertial pos="0 0 -0.0166" mass="0.1279" diaginertia="8.2e-05 8.9e-05 1.5e-05"/>
          <geom class="visual" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg"/>
          <geom name="FL_upper_leg" class="contact" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg" contype="2" conaffinity="3"/>
          <body name="FL_lower_leg" pos="0 0 -0.0751">
            <joint name="FL_knee" axis="0 1 0" range="-3.1 1"/>
            <inertial pos="0 0 -0.0202" mass="0.0464" diaginertia="3.8e-05 3.5e-05 4e-06"/>
            <geom class="visual" type="cylinder" size="0.008 0.051001225475472645" pos="-0.01325 0 -0.04925" euler="0 -2.8787799717885303 0" material="leg"/>
            <geom name="FL_lower_leg" class="contact" type="cylinder" size="0.008 0.04100122547547265" pos="-0.010652023210918304 0 -0.039593369293413325" euler="0 -2.8787799717885303 0" material="leg" contype="2" conaffinity="3"/>
            <geom name="FL_foot" class="contact" type="sphere" size="0.011" pos="-0.0265 0 -0.0985" material="foot" contype="2" conaffinity="3"/>
            <site name="FL_foot" pos="-0.0265 0 -0.0985" size="0.002"/>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.101 -0.03625 0">
        <joint name="FR_hip_roll" axis="1 0 0" range="-0.6 0.6"/>
        <inertial pos="0 -0.0029 0" mass="0.0623" diaginertia="4e-06 1.5e-05 1.5e-05"/>
        <body name="FR_upper_leg" pos="0 -0.0236 0">
          <joint name="FR_hip_pitch" axis="0 1 0" range="-3.5 2.4"/>
          <inertial pos="0 0 -0.0166" mass="0.1279" diaginertia="8.2e-05 8.9e-05 1.5e-05"/>
          <geom class="visual" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg"/>
          <geom name="FR_upper_leg" class="contact" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg" contype="2" conaffinity="3"/>
          <body name="FR_lower_leg" pos="0 0 -0.0751">
            <joint name="FR_knee" axis="0 1 0" range="-3.1 1"/>
            <inertial pos="0 0 -0.0202" mass="0.0464" diaginertia="3.8e-05 3.5e-05 4e-06"/>
            <geom class="visual" type="cylinder" size="0.008 0.051001225475472645" pos="-0.01325 0 -0.04925" euler="0 -2.8787799717885303 0" material="leg"/>
            <geom name="FR_lower_leg" class="contact" type="cylinder" size="0.008 0.04100122547547265" pos="-0.010652023210918304 0 -0.039593369293413325" euler="0 -2.8787799717885303 0" material="leg" contype="2" conaffinity="3"/>
            <geom name="FR_foot" class="contact" type="sphere" size="0.011" pos="-0.0265 0 -0.0985" material="foot" contype="2" conaffinity="3"/>
            <site name="FR_foot" pos="-0.0265 0 -0.0985" size="0.002"/>
          </body>
        </body>
      </body>
      <body name="BL_hip" pos="-0.101 0.03625 0">
        <joint name="BL_hip_roll" axis="1 0 0" range="-0.6 0.6"/>
        <inertial pos="0 0.0029 0" mass="0.0623" diaginertia="4e-06 1.5e-05 1.5e-05"/>
        <body name="BL_upper_leg" pos="0 0.0236 0">
          <joint name="BL_hip_pitch" axis="0 1 0" range="-2.4 3.5"/>
          <inertial pos="0 0 -0.0166" mass="0.1279" diaginertia="8.2e-05 8.9e-05 1.5e-05"/>
          <geom class="visual" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg"/>
          <geom name="BL_upper_leg" class="contact" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg" contype="2" conaffinity="3"/>
          <body name="BL_lower_leg" pos="0 0 -0.0751">
            <joint name="BL_knee" axis="0 1 0" range="-1 3.1"/>
            <inertial pos="0 0 -0.0202" mass="0.0464" diaginertia="3.8e-05 3.5e-05 4e-06"/>
            <geom class="visual" type="cylinder" size="0.008 0.051001225475472645" pos="0.01325 0 -0.04925" euler="0 2.8787799717885303 0" material="leg"/>
            <geom name="BL_lower_leg" class="contact" type="cylinder" size="0.008 0.04100122547547265" pos="0.010652023210918304 0 -0.039593369293413325" euler="0 2.8787799717885303 0" material="leg" contype="2" conaffinity="3"/>
            <geom name="BL_foot" class="contact" type="sphere" size="0.011" pos="0.0265 0 -0.0985" material="foot" contype="2" conaffinity="3"/>
            <site name="BL_foot" pos="0.0265 0 -0.0985" size="0.002"/>
          </body>
        </body>
      </body>
      <body name="BR_hip" pos="-0.101 -0.03625 0">
        <joint name="BR_hip_roll" axis="1 0 0" range="-0.6 0.6"/>
        <inertial pos="0 -0.0029 0" mass="0.0623" diaginertia="4e-06 1.5e-05 1.5e-05"/>
        <body name="BR_upper_leg" pos="0 -0.0236 0">
          <joint name="BR_hip_pitch" axis="0 1 0" range="-2.4 3.5"/>
          <inertial pos="0 0 -0.0166" mass="0.1279" diaginertia="8.2e-05 8.9e-05 1.5e-05"/>
          <geom class="visual" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg"/>
          <geom name="BR_upper_leg" class="contact" type="cylinder" size="0.008 0.03755" pos="0 0 -0.03755" euler="0 3.141592653589793 0" material="leg" contype="2" conaffinity="3"/>
          <body name="BR_lower_leg" pos="0 0 -0.0751">
            <joint name="BR_knee" axis="0 1 0" range="-1 3.1"/>
            <inertial pos="0 0 -0.0202" mass="0.0464" diaginertia="3.8e-05 3.5e-05 4e-06"/>
            <geom class="visual" type="cylinder" size="0.008 0.051001225475472645" pos="0.01325 0 -0.04925" euler="0 2.8787799717885303 0" material="leg"/>
            <geom name="BR_lower_leg" class="contact" type="cylinder" size="0.008 0.04100122547547265" pos="0.010652023210918304 0 -0.039593369293413325" euler="0 2.8787799717885303 0" material="leg" contype="2" conaffinity="3"/>
            <geom name="BR_foot" class="contact" type="sphere" size="0.011" pos="0.0265 0 -0.0985" material="foot" contype="2" conaffinity="3"/>
            <site name="BR_foot" pos="0.0265 0 -0.0985" size="0.002"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint name="FL_hip_roll" joint1="FL_hip_roll" polycoef="0.1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="FL_hip_pitch" joint1="FL_hip_pitch" polycoef="1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="FL_knee" joint1="FL_knee" polycoef="-1.55 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="FR_hip_roll" joint1="FR_hip_roll" polycoef="-0.1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="FR_hip_pitch" joint1="FR_hip_pitch" polycoef="1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="FR_knee" joint1="FR_knee" polycoef="-1.55 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="BL_hip_roll" joint1="BL_hip_roll" polycoef="0.1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="BL_hip_pitch" joint1="BL_hip_pitch" polycoef="-1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="BL_knee" joint1="BL_knee" polycoef="1.55 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="BR_hip_roll" joint1="BR_hip_roll" polycoef="-0.1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="BR_hip_pitch" joint1="BR_hip_pitch" polycoef="-1 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
    <joint name="BR_knee" joint1="BR_knee" polycoef="1.55 0 0 0 0" solref="-100000 -1000" solimp="0.9999 0.9999 0.001 0.5 2"/>
  </equality>
  <actuator>
    <motor name="FL_hip_roll" joint="FL_hip_roll" forcerange="-2.5 2.5"/>
    <motor name="FL_hip_pitch" joint="FL_hip_pitch" forcerange="-2.5 2.5"/>
    <motor name="FL_knee" joint="FL_knee" forcerange="-2.5 2.5"/>
    <motor name="FR_hip_roll" joint="FR_hip_roll" forcerange="-2.5 2.5"/>
    <motor name="FR_hip_pitch" joint="FR_hip_pitch" forcerange="-2.5 2.5"/>
    <motor name="FR_knee" joint="FR_knee" forcerange="-2.5 2.5"/>
    <motor name="BL_hip_roll" joint="BL_hip_roll" forcerange="-2.5 2.5"/>
    <motor name="BL_hip_pitch" joint="BL_hip_pitch" forcerange="-2.5 2.5"/>
    <motor name="BL_knee" joint="BL_knee" forcerange="-2.5 2.5"/>
    <motor name="BR_hip_roll" joint="BR_hip_roll" forcerange="-2.5 2.5"/>
    <motor name="BR_hip_pitch" joint="BR_hip_pitch" forcerange="-2.5 2.5"/>
    <motor name="BR_knee" joint="BR_knee" forcerange="-2.5 2.5"/>
  </actuator>
</mujoco>
