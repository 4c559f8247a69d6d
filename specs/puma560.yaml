# puma560: the Unimation Puma 560 with the standard parameter set of Peter Corke's Robotics
# Toolbox (mdl_puma560: standard DH, the kinematics of Paul & Zhang and the dynamics of
# Armstrong, Khatib & Burdick as collected by Corke & Armstrong-Helouvry, "A search for
# consensus among model parameters reported for the PUMA 560 robot", ICRA 1994).
# Link masses (kg), centres of mass (m, link frame) and inertias about them (kg m^2,
# [Ixx Iyy Izz Ixy Ixz Iyz]) exactly as the toolbox gives them; no friction, no motor
# inertia (the toolbox's Jm, G, B, Tc are left out). Joint limits from the toolbox's qlim.
# Chosen by us (not in the toolbox): the uncertainty set (+-5 % mass and inertia, +-1 %
# length, payload 0-2.5 kg, the Puma's rated load), the torque limits, the trajectory, gains.
name: puma560
robot:
  kinematics: dh_standard
  gravity: [0, 0, -9.81]
  links:
    - {name: link1, d: 0, a: 0, alpha: 1.5707963267948966, mass: 0,
       com: [0, 0, 0], inertia: [0, 0.35, 0, 0, 0, 0], q_limits: [-2.7925, 2.7925]}
    - {name: link2, d: 0, a: 0.4318, alpha: 0, mass: 17.4,
       com: [-0.3638, 0.006, 0.2275], inertia: [0.13, 0.524, 0.539, 0, 0, 0], q_limits: [-0.7854, 3.9270]}
    - {name: link3, d: 0.15005, a: 0.0203, alpha: -1.5707963267948966, mass: 4.8,
       com: [-0.0203, -0.0141, 0.070], inertia: [0.066, 0.086, 0.0125, 0, 0, 0], q_limits: [-3.9270, 0.7854]}
    - {name: link4, d: 0.4318, a: 0, alpha: 1.5707963267948966, mass: 0.82,
       com: [0, 0.019, 0], inertia: [1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0], q_limits: [-1.9199, 2.9671]}
    - {name: link5, d: 0, a: 0, alpha: -1.5707963267948966, mass: 0.34,
       com: [0, 0, 0], inertia: [0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0], q_limits: [-1.7453, 1.7453]}
    - {name: link6, d: 0, a: 0, alpha: 0, mass: 0.09,
       com: [0, 0, 0.032], inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0], q_limits: [-4.6426, 4.6426]}
  torque_limits: [97.6, 186.4, 89.4, 24.2, 20.1, 21.3]   # N m, assumed by us
uncertainty:
  mass: 0.05
  length: 0.01
  inertia: 0.05
  payload: [0, 2.5]
true_plant:
  factor: 0.99
payloads: [0, 1.0, 2.5]
trajectory:
  type: cycloidal
  q_init: [0, 0.7854, -1.5708, 0, 0.5, 0]
  q_final: [0.8, 0.3, -0.9, 0.5, 0.9, 0.6]
  duration: 2s
controllers: [ctm, theorem1, theorem2]
ctm: {kp: 100, kv: 20, tgamma: 10ms}
gains: {kv: 20, kp: 100, ks: 100, ko: 10, gamma: 0.1, delta: 0.01}
sampling: {talpha: 1ms, tbeta: [10ms, 50ms], substeps: 10}
