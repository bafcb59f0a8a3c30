#include "rigid_body.h"

#include <algorithm>
#include <array>
#include <numbers>

namespace lauv::sim {

namespace {
// ODE needs one global initialisation per process before any world exists.
struct OdeLibrary {
  OdeLibrary() { dInitODE2(0); }
  ~OdeLibrary() { dCloseODE(); }
};
void ensure_ode_initialised() { static OdeLibrary library; }

Matrix3 from_ode(const dReal* m) {
  Matrix3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i * 4 + j];
  return r;
}
}  // namespace

RigidBody::RigidBody(const RigidBodySetup& s) : mass_kg_(s.mass_kg), inertia_at_cg_(s.inertia_at_cg_kgm2) {
  ensure_ode_initialised();
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, 0);
  body_ = dBodyCreate(world_);
  dMass mass;
  const Matrix3& i = s.inertia_at_cg_kgm2;
  dMassSetParameters(&mass, s.mass_kg, 0, 0, 0, i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2));
  dBodySetMass(body_, &mass);
  // The model's torque already is I * alpha: ODE must not add its own (implicit) gyroscopic term.
  dBodySetGyroscopicMode(body_, 0);
  dBodySetAutoDisableFlag(body_, 0);

  if (s.seabed_enabled) {
    space_ = dSimpleSpaceCreate(nullptr);
    // Plane a x + b y + c z = d with its normal pointing up (-z in NED): solid below z = depth.
    seabed_ = dCreatePlane(space_, 0, 0, -1, -s.seabed_depth_m);
    const double cylinder_length = std::max(0.0, s.hull_length_m - 2 * s.hull_radius_m);
    hull_ = dCreateCapsule(space_, s.hull_radius_m, cylinder_length);
    dGeomSetBody(hull_, body_);
    dMatrix3 along_x;
    dRFromAxisAndAngle(along_x, 0, 1, 0, std::numbers::pi / 2);  // capsule axis is its local z
    dGeomSetOffsetRotation(hull_, along_x);
    dGeomSetOffsetPosition(hull_, s.hull_centre_from_cg_m.x(), s.hull_centre_from_cg_m.y(), s.hull_centre_from_cg_m.z());
    contacts_ = dJointGroupCreate(0);
  }
}

RigidBody::~RigidBody() {
  if (contacts_ != nullptr) dJointGroupDestroy(contacts_);
  if (space_ != nullptr) dSpaceDestroy(space_);  // destroys the geoms in it
  dWorldDestroy(world_);                         // destroys the body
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

bool RigidBody::step(const Vector3& f, const Vector3& t, double dt_s) {
  dBodyAddForce(body_, f.x(), f.y(), f.z());
  dBodyAddTorque(body_, t.x(), t.y(), t.z());
  bool touching = false;
  if (hull_ != nullptr) {
    std::array<dContact, 4> contact{};
    const int n = dCollide(hull_, seabed_, static_cast<int>(contact.size()), &contact[0].geom, sizeof(dContact));
    for (int k = 0; k < n; ++k) {
      contact[k].surface.mode = dContactBounce | dContactSoftERP | dContactSoftCFM;
      contact[k].surface.mu = 0.5;        // sand/mud on an aluminium hull
      contact[k].surface.bounce = 0.1;
      contact[k].surface.bounce_vel = 0.05;
      contact[k].surface.soft_erp = 0.2;
      contact[k].surface.soft_cfm = 1e-4;
      dJointID joint = dJointCreateContact(world_, contacts_, &contact[k]);
      dJointAttach(joint, body_, nullptr);
    }
    touching = n > 0;
  }
  dWorldStep(world_, dt_s);
  if (contacts_ != nullptr) dJointGroupEmpty(contacts_);
  return touching;
}

}  // namespace lauv::sim
