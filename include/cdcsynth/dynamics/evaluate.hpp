#pragma once
// The dynamics terms of (1) at one state, for printing and checking.
#include "cdcsynth/model/robot.hpp"

namespace cdcsynth {

struct DynamicsTerms {
  MatN D;        // kg m^2 (mass matrix)
  VecN h;        // N m, Coriolis/centrifugal + gravity: D q'' + h = tau
  VecN gravity;  // N m
  VecN tau;      // N m
  VecN ddq_check;  // rad/s^2, forward dynamics of tau (equals q'' up to round-off)
};

DynamicsTerms evaluate_dynamics(const RobotDescription& robot, const VecN& q, const VecN& qd,
                                const VecN& qdd);

}  // namespace cdcsynth
