#include "restoring.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lauv::sim {

double submerged_section_fraction(double centre_depth_m, double radius_m) {
  if (centre_depth_m >= radius_m) return 1.0;
  if (centre_depth_m <= -radius_m) return 0.0;
  const double h = radius_m + centre_depth_m;  // height of the wet circular segment
  const double a = radius_m - h;
  const double segment_area = radius_m * radius_m * std::acos(a / radius_m) - a * std::sqrt(std::max(0.0, 2 * radius_m * h - h * h));
  return segment_area / (std::numbers::pi * radius_m * radius_m);
}

RestoringResult restoring_force(const VehicleParams& p, const EnvironmentParams& env, double depth_m,
                                const Matrix3& body_to_earth) {
  const auto& rb = p.rigid_body;
  const Vector3 down_in_body = body_to_earth.transpose() * Vector3::UnitZ();
  const Vector3 r_g(0.0, 0.0, rb.z_G_m);

  RestoringResult result;
  Vector3 force = rb.weight_N * down_in_body;
  Vector3 moment = r_g.cross(rb.weight_N * down_in_body);

  const double radius_m = 0.5 * p.hull.diameter_m;
  const double half_length_m = 0.5 * p.hull.length_m;
  // Depth of the hull's highest point: below the surface, the paper's g(eta) holds exactly.
  const double shallowest_m = depth_m - half_length_m * std::abs(body_to_earth(2, 0)) - radius_m;
  if (!env.surface_enabled || shallowest_m >= 0.0) {
    force -= rb.buoyancy_N * down_in_body;
    result.force_body << force, moment;
    return result;
  }

  // Near the surface: the buoyant volume is a uniform cylinder centred on the CB, cut into
  // slices along x; each slice's buoyancy acts at its own position.
  const int slices = std::max(1, p.hull.buoyancy_slices);
  const double slice_length_m = p.hull.length_m / slices;
  double wet_fraction_sum = 0.0;
  for (int i = 0; i < slices; ++i) {
    const double x_m = -half_length_m + (i + 0.5) * slice_length_m;
    const double slice_depth_m = depth_m + body_to_earth(2, 0) * x_m;
    const double wet = submerged_section_fraction(slice_depth_m, radius_m);
    if (wet <= 0.0) continue;
    wet_fraction_sum += wet;
    const Vector3 buoyancy = -(rb.buoyancy_N * wet / slices) * down_in_body;
    force += buoyancy;
    moment += Vector3(x_m, 0.0, 0.0).cross(buoyancy);
  }
  result.submerged_fraction = wet_fraction_sum / slices;
  result.force_body << force, moment;
  return result;
}

}  // namespace lauv::sim
