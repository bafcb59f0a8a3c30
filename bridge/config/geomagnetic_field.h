// The Earth's magnetic field at a place and date from the World Magnetic Model, through
// GeographicLib's MagneticModel (the model data are built from config/magnetic/ by
// tools/wmm-convert). The bridge uses it to fill the environment's field vector, so the
// AHRS twin's heading sees the declination a real compass sees there.
#pragma once

#include <stdexcept>
#include <string>

#include "kinematics.h"

namespace lauv::bridge {

struct MagneticSample {
  sim::Vector3 field_ned_T;  // north, east, down
  double declination_deg = 0.0;  // east of true north positive
  double inclination_deg = 0.0;  // down positive
  double total_nT = 0.0;
};

class GeomagneticError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The folder with the model files: $LAUV_HIL_MAGNETIC_PATH, else the search of data_paths.h.
std::string magnetic_model_dir();

// height_m above the WGS84 ellipsoid; year as a decimal year (2026.5 = early July 2026).
// Throws GeomagneticError naming the model and folder when the data are missing or the date
// lies outside the model's validity.
MagneticSample magnetic_field(const std::string& model_name, double latitude_deg, double longitude_deg,
                              double height_m, double year, const std::string& model_dir = magnetic_model_dir());

}  // namespace lauv::bridge
