// Weight and buoyancy, -g(eta) of the paper, including the sea surface: a partly emerged
// hull loses the buoyancy of its dry part, so the slightly buoyant vehicle floats.
#pragma once

#include "kinematics.h"
#include "vehicle_params.h"

namespace lauv::sim {

struct RestoringResult {
  Vector6 force_body;             // generalized force at the CB, body frame
  double submerged_fraction = 1;  // of the hull volume, 0..1
};

// depth_m is the CB's depth (z, positive down); the sea surface is z = 0.
RestoringResult restoring_force(const VehicleParams& params, const EnvironmentParams& env, double depth_m,
                                const Matrix3& body_to_earth);

// Fraction of a circular section of the given radius below the surface when its centre is at
// depth centre_depth_m.
double submerged_section_fraction(double centre_depth_m, double radius_m);

}  // namespace lauv::sim
