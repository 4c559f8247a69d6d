# paper3dof-rods-urdf: specs/paper3dof-rods.yaml with the kinematics and inertias read from
# specs/urdf/paper3dof-rods.urdf (the same robot in URDF form; both must give the same D
# and h). Everything else - uncertainty, scenario, gains - is the same as there.
name: paper3dof-rods-urdf
robot:
  kinematics: urdf
  urdf: urdf/paper3dof-rods.urdf   # relative to this file
  gravity: [0, 0, -9.81]
uncertainty:                       # relative bounds, independent per parameter
  mass: 0.01
  length: 0.01
  inertia: 0.01
  payload: [0, 0.5]                # kg
true_plant:                        # the paper's scenario: every parameter = model / 1.01
  factor: 0.99009900990099
payloads: [0, 0.3, 0.5]            # kg
trajectory:
  type: cycloidal
  q_init: [0.4, -0.1, 0.2]         # rad
  q_final: [-0.1, 0.3, 0.65]       # rad
  duration: 2s
controllers: [ctm, theorem1, theorem2]
ctm: {kp: 100, kv: 100, tgamma: 10ms, timing: paper}
gains: {kv: 20, kp: 100, ks: 100, ko: 10, gamma: 0.1, delta: 0.01}
sampling: {talpha: 1ms, tbeta: [10ms, 50ms], substeps: 10}
analysis: {seed: 1, budget: 20000, kappa: auto}
