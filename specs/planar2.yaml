# planar2: a 2-link planar arm in a vertical plane, the closed-form check.
# Source: the textbook two-link arm (e.g. Spong, Hutchinson & Vidyasagar, "Robot Modeling
# and Control", Sec. 7.4.2) with uniform rods: m = 1 kg, l = 0.5 m, centre of mass at
# mid-length, inertia m l^2/12 = 0.0208333 kg m^2 about the transverse axes.
# The arm moves in the base x-y plane; gravity points along -y, so that plane is vertical.
# q1 is measured from the +x (horizontal) axis, q2 relative to link 1.
name: planar2
robot:
  kinematics: dh_standard
  gravity: [0, -9.81, 0]
  links:
    - {name: link1, a: 0.5, alpha: 0, d: 0, mass: 1.0, com: [-0.25, 0, 0],
       inertia: [0, 0.0208333333333333333, 0.0208333333333333333, 0, 0, 0]}
    - {name: link2, a: 0.5, alpha: 0, d: 0, mass: 1.0, com: [-0.25, 0, 0],
       inertia: [0, 0.0208333333333333333, 0.0208333333333333333, 0, 0, 0]}
uncertainty:
  mass: 0.05
  length: 0.01
  inertia: 0.05
  payload: [0, 0.5]
trajectory:
  type: cycloidal
  q_init: [0.0, 0.0]
  q_final: [0.5, 0.5]
  duration: 2s
controllers: [ctm, theorem1, theorem2]
