#include "physics_world.h"

#include <algorithm>
#include <array>
#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <numbers>

namespace lauv::sim {

namespace {
constexpr std::size_t kKeptSolverTexts = 4;

std::mutex g_solver_messages_mutex;
SolverMessages g_solver_messages;

void keep_ode_message(int number, const char* format, va_list arguments) {
  char text[256];
  std::vsnprintf(text, sizeof text, format, arguments);
  const std::lock_guard<std::mutex> lock(g_solver_messages_mutex);
  ++g_solver_messages.count;
  if (g_solver_messages.texts.size() < kKeptSolverTexts)
    g_solver_messages.texts.push_back("ODE message " + std::to_string(number) + ": " + text);
}

// ODE needs one global initialisation per process before any world exists.
struct OdeLibrary {
  OdeLibrary() {
    dInitODE2(0);
    dSetMessageHandler(keep_ode_message);
  }
  ~OdeLibrary() { dCloseODE(); }
};
void ensure_ode_initialised() { static OdeLibrary library; }

constexpr int kMaxContactsPerPair = 4;

// Surfaces: sand/mud on an aluminium hull; hull on hull (painted aluminium, a knock). ERP and
// CFM make a contact a spring and damper, k = ERP / (CFM h): on the seabed 200 kN/m at 10 ms;
// hull on hull 40 kN/m, a knock of about 50 ms as the nose cones give (two 18 kg hulls at
// 3 m/s close about 4 cm), long enough for a 50 Hz AHRS to sample it.
void set_surface(dSurfaceParameters& s, bool with_seabed) {
  s.mode = dContactBounce | dContactSoftERP | dContactSoftCFM;
  s.mu = with_seabed ? 0.5 : 0.3;
  s.bounce = with_seabed ? 0.1 : 0.3;
  s.bounce_vel = 0.05;
  s.soft_erp = 0.2;
  s.soft_cfm = with_seabed ? 1e-4 : 5e-4;
}
}  // namespace

SolverMessages take_solver_messages() {
  const std::lock_guard<std::mutex> lock(g_solver_messages_mutex);
  SolverMessages taken = std::move(g_solver_messages);
  g_solver_messages = SolverMessages{};
  return taken;
}

PhysicsWorld::PhysicsWorld(const PhysicsWorldSetup& setup) {
  ensure_ode_initialised();
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, 0);
  space_ = dHashSpaceCreate(nullptr);
  if (setup.seabed_enabled) {
    // Plane a x + b y + c z = d with its normal pointing up (-z in NED): solid below z = depth.
    seabed_ = dCreatePlane(space_, 0, 0, -1, -setup.seabed_depth_m);
  }
  contact_joints_ = dJointGroupCreate(0);
}

PhysicsWorld::~PhysicsWorld() {
  dJointGroupDestroy(contact_joints_);
  dSpaceDestroy(space_);  // destroys the geoms in it
  dWorldDestroy(world_);  // destroys the bodies
}

int PhysicsWorld::add_body(dBodyID* body, dGeomID* hull, double radius_m, double length_m, const Vector3& centre) {
  *body = dBodyCreate(world_);
  const double cylinder_length = std::max(0.0, length_m - 2 * radius_m);
  *hull = dCreateCapsule(space_, radius_m, cylinder_length);
  dGeomSetBody(*hull, *body);
  dMatrix3 along_x;
  dRFromAxisAndAngle(along_x, 0, 1, 0, std::numbers::pi / 2);  // a capsule's axis is its local z
  dGeomSetOffsetRotation(*hull, along_x);
  dGeomSetOffsetPosition(*hull, centre.x(), centre.y(), centre.z());
  const int index = static_cast<int>(bodies_.size());
  dGeomSetData(*hull, reinterpret_cast<void*>(static_cast<std::intptr_t>(index)));
  bodies_.push_back(*body);
  return index;
}

void PhysicsWorld::near_callback(void* self, dGeomID a, dGeomID b) { static_cast<PhysicsWorld*>(self)->collide_pair(a, b); }

void PhysicsWorld::collide_pair(dGeomID a, dGeomID b) {
  // The seabed as the second geom: contact normals then point from it into the hull.
  if (a == seabed_) std::swap(a, b);
  std::array<dContact, kMaxContactsPerPair> contact{};
  const int n = dCollide(a, b, kMaxContactsPerPair, &contact[0].geom, sizeof(dContact));
  if (n <= 0) return;
  const bool with_seabed = b == seabed_;
  const int index_a = static_cast<int>(reinterpret_cast<std::intptr_t>(dGeomGetData(a)));
  const int index_b = with_seabed ? WorldContact::kSeabed : static_cast<int>(reinterpret_cast<std::intptr_t>(dGeomGetData(b)));
  int deepest = 0;
  for (int k = 0; k < n; ++k) {
    set_surface(contact[k].surface, with_seabed);
    dJointID joint = dJointCreateContact(world_, contact_joints_, &contact[k]);
    dJointAttach(joint, dGeomGetBody(a), with_seabed ? nullptr : dGeomGetBody(b));
    if (contact[k].geom.depth > contact[deepest].geom.depth) deepest = k;
  }
  WorldContact c;
  c.body_a = with_seabed ? index_a : std::min(index_a, index_b);
  c.body_b = with_seabed ? WorldContact::kSeabed : std::max(index_a, index_b);
  const dReal* p = contact[deepest].geom.pos;
  c.position_ned_m = Vector3(p[0], p[1], p[2]);
  c.penetration_m = contact[deepest].geom.depth;
  contacts_.push_back(c);
}

const std::vector<WorldContact>& PhysicsWorld::step(double dt_s) {
  contacts_.clear();
  dSpaceCollide(space_, this, &PhysicsWorld::near_callback);
  dWorldStep(world_, dt_s);
  dJointGroupEmpty(contact_joints_);
  return contacts_;
}

bool PhysicsWorld::touched(int body) const {
  return std::any_of(contacts_.begin(), contacts_.end(), [body](const WorldContact& c) { return c.body_a == body || c.body_b == body; });
}

}  // namespace lauv::sim
