# Written by `cdcsynth synth specs/paper3dof.yaml --objective ko --tbeta 10ms --json reports/synth/paper3dof-payload0.3-ko-10ms.json --markdown reports/synth/paper3dof-payload0.3-ko-10ms.md --payload 0:0.3 --write-spec reports/synth/paper3dof-payload0.3-ko-10ms.yaml`:
# gains synthesized (objective ko), certified by Theorem 1 (39) (split) with proven upper bounds of N, M; every other line as in specs/paper3dof.yaml.
# paper3dof: the 3-DOF arm of paper.md, Section 4, as we read it (its Figure 1 is missing).
# Numbers from the paper: waist inertia D = 0.0213 kg m^2 about the vertical axis;
# m1 = m2 = 0.782 kg and l1 = l2 = 0.23 m for the two arm links (our links 2 and 3);
# 1 % modelling error on every mass, length and inertia; payloads 0, 0.3, 0.5 kg;
# T_alpha = 1 ms, T_beta = 10 or 50 ms, T_gamma = 10 ms; CTM gains Kp = 100, Kv = 100
# (the text; the caption of Figure 2 says Kv = 20); proposed Kv = 20, "Ki" = Kp = 100,
# ks = 100, ko = 10, gamma = 0.1; trajectory q_init -> q_final in 2 s (cycloidal profile,
# corrected per notes.md).
# Our reading (notes.md, issue #2): joint 1 a waist about the vertical axis whose own link
# has only the inertia 0.0213 kg m^2 about that axis; joints 2 (shoulder) and 3 (elbow)
# about horizontal axes, the elbow angle relative to link 2; each arm link's mass is a
# point mass at its distal end; zero angles = arm straight up; payload at the tip.
# Not in the paper, chosen by us: Delta = 0.01 rad/s, torque limits 10 N m per joint.
# Standard DH: frame 1 has y1 vertical (alpha1 = 90 deg), so the waist inertia is Iyy.
name: paper3dof
robot:
  kinematics: dh_standard
  gravity: [0, 0, -9.81]          # m/s^2, base frame (z up)
  links:
    - {name: waist, a: 0, alpha: 1.5707963267948966, d: 0, offset: 0,
       mass: 0, com: [0, 0, 0], inertia: [0, 0.0213, 0, 0, 0, 0],
       torque_limit: 10, q_limits: [-3.1416, 3.1416]}
    - {name: upper_arm, a: 0.23, alpha: 0, d: 0, offset: 1.5707963267948966,
       mass: 0.782, com: [0, 0, 0], inertia: [0, 0, 0, 0, 0, 0],
       torque_limit: 10, q_limits: [-3.1416, 3.1416]}
    - {name: forearm, a: 0.23, alpha: 0, d: 0, offset: 0,
       mass: 0.782, com: [0, 0, 0], inertia: [0, 0, 0, 0, 0, 0],
       torque_limit: 10, q_limits: [-3.1416, 3.1416]}
  tool: {xyz: [0, 0, 0]}           # the payload sits at the tip of link 3
uncertainty: {mass: 0.01, length: 0.01, inertia: 0.01, payload: [0, 0.3]}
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
gains: {kv: 20, kp: 100, ks: 176.43, ko: 65.987, gamma: 0.21661, delta: 0.080124}
sampling: {talpha: 0.001, tbeta: [0.01], substeps: 10}
analysis: {seed: 1, budget: 20000, kappa: auto}
