#include "rigid_body.h"

namespace lauv::sim {

namespace {
Matrix3 from_ode(const dReal* m) {
  Matrix3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i * 4 + j];
  return r;
}
}  // namespace

RigidBody::RigidBody(PhysicsWorld& world, const RigidBodySetup& s) : mass_kg_(s.mass_kg), inertia_at_cg_(s.inertia_at_cg_kgm2) {
  index_ = world.add_body(&body_, &hull_, s.hull_radius_m, s.hull_length_m, s.hull_centre_from_cg_m);
  dMass mass;
  const Matrix3& i = s.inertia_at_cg_kgm2;
  dMassSetParameters(&mass, s.mass_kg, 0, 0, 0, i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2));
  dBodySetMass(body_, &mass);
  // The model's torque already is I * alpha: ODE must not add its own (implicit) gyroscopic term.
  dBodySetGyroscopicMode(body_, 0);
  dBodySetAutoDisableFlag(body_, 0);
}

void RigidBody::set_pose(const Vector3& p, const Matrix3& r) {
  dBodySetPosition(body_, p.x(), p.y(), p.z());
  dMatrix3 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[i * 4 + j] = r(i, j);
    m[i * 4 + 3] = 0;
  }
  dBodySetRotation(body_, m);
}

void RigidBody::set_velocity(const Vector3& v, const Vector3& w) {
  dBodySetLinearVel(body_, v.x(), v.y(), v.z());
  dBodySetAngularVel(body_, w.x(), w.y(), w.z());
}

Vector3 RigidBody::position() const {
  const dReal* p = dBodyGetPosition(body_);
  return {p[0], p[1], p[2]};
}
Matrix3 RigidBody::rotation() const { return from_ode(dBodyGetRotation(body_)); }
Vector3 RigidBody::linear_velocity() const {
  const dReal* v = dBodyGetLinearVel(body_);
  return {v[0], v[1], v[2]};
}
Vector3 RigidBody::angular_velocity() const {
  const dReal* w = dBodyGetAngularVel(body_);
  return {w[0], w[1], w[2]};
}

void RigidBody::add_force_and_torque(const Vector3& f, const Vector3& t) {
  dBodyAddForce(body_, f.x(), f.y(), f.z());
  dBodyAddTorque(body_, t.x(), t.y(), t.z());
}

}  // namespace lauv::sim
