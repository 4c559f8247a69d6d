# ur5: the Universal Robots UR5 of Gepetto/example-robot-data, loaded from the URDF exactly
# as that project publishes it: specs/urdf/ur5_robot.urdf is
# robots/ur_description/urdf/ur5_robot.urdf at commit 39aa94379908fa743da90b21dc9e1fb8308f746b
# (git blob 12736589b7007e07fc0c73b24ffdace2c724b96e), BSD-3-Clause, licence in
# specs/urdf/ur5_robot.LICENSE.txt (specs/urdf/README.md says how to check the bytes).
# From the URDF: kinematics, masses, centres of mass, inertias, joint limits (position,
# effort 150/28 N m, velocity 3.15/3.2 rad/s); its <dynamics damping="0" friction="0"/> give
# no friction. The chain is the URDF root ("world") to tool0, the UR controller's flange
# frame; the massless fixed frames base, ee_link and tool0 are merged (cdcsynth analyze
# lists what was merged). cdcsynth warns that the URDF's wrist inertias are implausible for
# 1.2 kg links (radius of gyration 0.42 m); they are used as published.
# Chosen by us (not in the URDF): the uncertainty set (+-5 % mass and inertia, +-1 %
# length, payload 0-1 kg), the true plant, the trajectory (inside the joint limits), the
# gains, and the sampling: T_alpha = 2 ms is the UR e-Series real-time rate (500 Hz).
name: ur5
robot:
  urdf: urdf/ur5_robot.urdf     # relative to this file
  tip: tool0
  gravity: [0, 0, -9.81]        # the URDF root's z is up
uncertainty:
  mass: 0.05
  length: 0.01
  inertia: 0.05
  payload: [0, 1]               # kg
true_plant:
  factor: 0.99
payloads: [0, 0.5, 1]           # kg
trajectory:
  type: cycloidal
  q_init: [0, -1.5708, 1.5708, -1.5708, -1.5708, 0]    # rad
  q_final: [0.6, -1.2, 1.2, -1.3, -1.2, 0.4]          # rad
  duration: 2s
controllers: [ctm, theorem1, theorem2]
ctm: {kp: 100, kv: 20, tgamma: 10ms}
gains: {kv: 20, kp: 100, ks: 100, ko: 10, gamma: 0.1, delta: 0.01}
sampling: {talpha: 2ms, tbeta: [10ms], substeps: 10}
analysis: {seed: 1, budget: 20000, kappa: auto}
