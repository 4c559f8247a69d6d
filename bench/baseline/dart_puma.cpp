#include "dart_puma.hpp"

#include <algorithm>
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/RevoluteJoint.hpp>
#include <dart/dynamics/Skeleton.hpp>
#include <string>

namespace dart_baseline {

namespace {
struct Robot {
  dart::dynamics::SkeletonPtr skel;
  Eigen::VectorXd q, v, x;  // reused buffers: no allocation in the timed calls
};
}  // namespace

void* create(const BodyArrays* bodies, int n, const double gravity[3]) {
  using namespace dart::dynamics;
  auto* r = new Robot;
  r->skel = Skeleton::create("robot");
  BodyNode* parent = nullptr;
  for (int i = 0; i < n; ++i) {
    const BodyArrays& b = bodies[i];
    RevoluteJoint::Properties jp;
    jp.mName = "joint" + std::to_string(i + 1);
    jp.mAxis = Eigen::Vector3d::UnitZ();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(b.R);
    T.translation() = Eigen::Vector3d(b.p[0], b.p[1], b.p[2]);
    jp.mT_ParentBodyToJoint = T;
    auto pair = r->skel->createJointAndBodyNodePair<RevoluteJoint>(
        parent, jp, BodyNode::AspectProperties("body" + std::to_string(i + 1)));
    BodyNode* bn = pair.second;
    bn->setMass(std::max(b.mass, 1e-9));  // DART rejects a zero mass
    bn->setLocalCOM(Eigen::Vector3d(b.com[0], b.com[1], b.com[2]));
    const double* I = b.inertia;
    bn->setMomentOfInertia(I[0], I[4], I[8], I[1], I[2], I[5]);
    parent = bn;
  }
  r->skel->setGravity(Eigen::Vector3d(gravity[0], gravity[1], gravity[2]));
  r->q.resize(n);
  r->v.resize(n);
  r->x.resize(n);
  return r;
}

void inverse_dynamics(void* robot, const double* q, const double* v, const double* a, double* tau) {
  auto* r = static_cast<Robot*>(robot);
  const int n = static_cast<int>(r->q.size());
  std::copy(q, q + n, r->q.data());
  std::copy(v, v + n, r->v.data());
  std::copy(a, a + n, r->x.data());
  r->skel->setPositions(r->q);
  r->skel->setVelocities(r->v);
  r->skel->setAccelerations(r->x);
  r->skel->computeInverseDynamics();
  const Eigen::VectorXd& f = r->skel->getForces();
  std::copy(f.data(), f.data() + n, tau);
}

void forward_dynamics(void* robot, const double* q, const double* v, const double* tau, double* ddq) {
  auto* r = static_cast<Robot*>(robot);
  const int n = static_cast<int>(r->q.size());
  std::copy(q, q + n, r->q.data());
  std::copy(v, v + n, r->v.data());
  std::copy(tau, tau + n, r->x.data());
  r->skel->setPositions(r->q);
  r->skel->setVelocities(r->v);
  r->skel->setForces(r->x);
  r->skel->computeForwardDynamics();
  const Eigen::VectorXd& a = r->skel->getAccelerations();
  std::copy(a.data(), a.data() + n, ddq);
}

void destroy(void* robot) { delete static_cast<Robot*>(robot); }

}  // namespace dart_baseline
