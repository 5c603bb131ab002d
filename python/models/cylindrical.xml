<!--
  The paper's three-link cylindrical (R2P) robot (docs/paper-scenario.md,
  docs/theory/dynamics.md), whose rigid-body dynamics are robot-model's
  CylindricalRobot with the paper's parameters:

    m_R = 1 kg (upper arm), m_B = 2 kg (base), L = 0.5 m, r_B = 0.1 m, g = 9.8 m/s^2
    M = diag(m_R, I(gamma), m_R),  I(gamma) = m_B r_B^2/2 + m_R L^2/12 + m_R (gamma - L/2)^2
    h = [(L/2 - gamma) m_R psid^2, m_R (2 gamma - L) gammad psid, 0],  G = [0, 0, m_R g]

  Bodies:
    base: a disc of mass m_B and radius r_B on the vertical axis, turned by
      the swing psi (hinge about z). Its axial inertia m_B r_B^2 / 2 = 0.01
      kg m^2 is the constant part of I(gamma) that is not the arm's. It does
      not move with the stroke, so it carries no potential energy.
    arm: a thin rod of mass m_R and length L along the base's x axis. The
      body's origin is the rod's outer end, the tool point
      (gamma cos psi, gamma sin psi, z); the reach gamma slides it along the
      base's x axis and the stroke z along the vertical, so its centre of
      mass, at -L/2 on the rod, is at distance |gamma - L/2| from the swing
      axis and the rod's inertia about that axis is
      m_R L^2 / 12 + m_R (gamma - L/2)^2 (parallel axes).
      Only its inertia about z enters the dynamics (the rod turns about z
      alone); the other two principal moments are those of a thin rod
      along x (0 about its own axis, here 1e-9 kg m^2 to keep a positive
      definite tensor; it never enters M, h or G).

  Joint order. MuJoCo orders qpos depth-first along the tree, so the swing,
  the base's joint, comes first: qpos = qvel = [psi, gamma, z]. The order
  gamma, psi, z of the project cannot be the qpos order of any kinematic
  tree with these dynamics: the first joint of a tree moves everything
  below it rigidly, so the kinetic energy never depends on its coordinate,
  while here M depends on gamma. The motors are declared in the project's
  order, so ctrl = u = [u_gamma, u_psi, u_z]; read q and qd through
  jnt_qposadr / jnt_dofadr by joint name (python/examples/mujoco_plant.py).

  No contacts (contype = conaffinity = 0, and the contact flag off), no
  joint damping, armature, friction loss, stiffness or limits; motors of
  gear 1 without control or force ranges; RK4 at the paper's sample period.
-->
<mujoco model="cylindrical">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <option timestep="1e-4" integrator="RK4" gravity="0 0 -9.8">
    <flag contact="disable"/>
  </option>

  <default>
    <joint damping="0" armature="0" frictionloss="0" stiffness="0" limited="false"/>
    <geom contype="0" conaffinity="0" group="1"/>
    <motor gear="1" ctrllimited="false" forcelimited="false"/>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0">
      <joint name="psi" type="hinge" axis="0 0 1" pos="0 0 0"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.005 0.005 0.01"/>
      <geom name="base" type="cylinder" size="0.1 0.02" rgba="0.5 0.5 0.6 1"/>
      <body name="arm" pos="0 0 0">
        <joint name="gamma" type="slide" axis="1 0 0" pos="0 0 0"/>
        <joint name="z" type="slide" axis="0 0 1" pos="0 0 0"/>
        <inertial pos="-0.25 0 0" mass="1" diaginertia="1e-9 0.020833333333333332 0.020833333333333332"/>
        <geom name="arm" type="capsule" fromto="-0.5 0 0 0 0 0" size="0.01" rgba="0.8 0.4 0.2 1"/>
        <site name="tool" pos="0 0 0" size="0.01"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="u_gamma" joint="gamma"/>
    <motor name="u_psi" joint="psi"/>
    <motor name="u_z" joint="z"/>
  </actuator>
</mujoco>
