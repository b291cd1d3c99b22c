<!-- The paper's 2-DOF planar arm as a MuJoCo model, matching SPEC section 1
     (scenarios/paper.toml [plant]): point masses m1 = 0.5 kg at the tip of
     link 1 (l1 = 1.0 m) and m2 = 1.5 kg at the tip of link 2 (l2 = 0.85 m),
     angles from the downward vertical, g = 9.81 m/s^2, viscous friction
     Fv = diag(0.5, 0.5) N m s/rad as joint damping. The arm swings in the
     x-z plane about the y axis. MuJoCo needs a positive rotational inertia
     of every moving body: 1e-9 kg m^2 about each mass (adds 2e-9 kg m^2 to
     H, against its smallest eigenvalue 0.082 kg m^2). Contacts are off.
     RK4 at h = Ts / 10 = 0.1 ms, the project's integrator and step; with
     RK4, MuJoCo treats joint damping explicitly, as the project's plant. -->
<mujoco model="ofastsmc-paper-arm">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="link1">
      <joint name="q1" type="hinge" axis="0 1 0" damping="0.5"/>
      <inertial pos="0 0 -1.0" mass="0.5" diaginertia="1e-9 1e-9 1e-9"/>
      <geom type="capsule" fromto="0 0 0 0 0 -1.0" size="0.02" mass="0"/>
      <body name="link2" pos="0 0 -1.0">
        <joint name="q2" type="hinge" axis="0 1 0" damping="0.5"/>
        <inertial pos="0 0 -0.85" mass="1.5" diaginertia="1e-9 1e-9 1e-9"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.85" size="0.02" mass="0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
