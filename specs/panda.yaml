# panda: the Franka Emika Panda arm of Drake, loaded from the URDF exactly as Drake
# published it: specs/urdf/panda_arm.urdf is
# manipulation/models/franka_description/urdf/panda_arm.urdf of RobotLocomotion/drake at
# commit c517547344073a2a0177f617d41eed5cd3bbe8c4 (the last before Drake moved its models
# to drake_models; git blob 7794b4606c10c2e49731a5f76d85fec6e0b012c9), Apache-2.0 for the
# URDF, licence and Drake's README in specs/urdf/panda_arm.LICENSE.txt, panda_arm.README.md.
# From the URDF: kinematics, masses, centres of mass, inertias, joint limits (position,
# effort 87/12 N m, velocity 2.175/2.61 rad/s) and the drive train: each joint's
# armature J_m G^2 = drake:rotor_inertia x drake:gear_ratio^2 (0.606, 0.606, 0.462, 0.462,
# 0.206, 0.206, 0.206 kg m^2, the reflected inertias Franka gives for the FR3). The URDF has
# no friction. The chain is panda_link0 to panda_link8 (the flange, a fixed frame merged
# into panda_link7).
# Chosen by us: the uncertainty set (+-5 % mass and inertia, +-1 % length, +-10 % armature,
# payload 0-1 kg), the true plant, the trajectory (around Franka's "ready" pose, inside the
# limits; q = 0 is not: joint 4 must stay in [-3.0718, -0.0698] rad), gains, and sampling:
# T_alpha = 1 ms is the Franka Control Interface's 1 kHz.
name: panda
robot:
  urdf: urdf/panda_arm.urdf     # relative to this file
  tip: panda_link8
  gravity: [0, 0, -9.81]        # panda_link0's z is up
uncertainty:
  mass: 0.05
  length: 0.01
  inertia: 0.05
  armature: 0.1
  payload: [0, 1]               # kg
true_plant:
  factor: 0.99
payloads: [0, 0.5, 1]           # kg
trajectory:
  type: cycloidal
  q_init: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]     # rad, Franka's "ready" pose
  q_final: [0.4, -0.5, 0.3, -2.0, 0.3, 1.9, 1.0]      # rad
  duration: 2s
controllers: [ctm, theorem1, theorem2]
ctm: {kp: 100, kv: 20, tgamma: 10ms}
gains: {kv: 20, kp: 100, ks: 100, ko: 10, gamma: 0.1, delta: 0.01}
sampling: {talpha: 1ms, tbeta: [10ms], substeps: 10}
analysis: {seed: 1, budget: 20000, kappa: auto}
