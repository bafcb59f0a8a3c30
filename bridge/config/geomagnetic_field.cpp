#include "geomagnetic_field.h"

#include <cstdlib>

#include <GeographicLib/MagneticModel.hpp>
#include <fmt/format.h>

#include "config/data_paths.h"

namespace lauv::bridge {

std::string magnetic_model_dir() { return magnetic_model_search_dir(); }

MagneticSample magnetic_field(const std::string& model_name, double latitude_deg, double longitude_deg,
                              double height_m, double year, const std::string& model_dir) {
  try {
    const GeographicLib::MagneticModel model(model_name, model_dir);
    if (year < model.MinTime() || year > model.MaxTime())
      throw GeomagneticError(fmt::format("{} is valid from {} to {}, not at {}", model.MagneticModelName(),
                                         model.MinTime(), model.MaxTime(), year));
    double east_nT = 0, north_nT = 0, up_nT = 0;
    model(year, latitude_deg, longitude_deg, height_m, east_nT, north_nT, up_nT);
    MagneticSample s;
    s.field_ned_T = sim::Vector3(north_nT, east_nT, -up_nT) * 1e-9;
    double horizontal = 0;
    GeographicLib::MagneticModel::FieldComponents(east_nT, north_nT, up_nT, horizontal, s.total_nT,
                                                   s.declination_deg, s.inclination_deg);
    return s;
  } catch (const GeographicLib::GeographicErr& e) {
    throw GeomagneticError(fmt::format("magnetic model '{}' in {}: {}", model_name, model_dir, e.what()));
  }
}

}  // namespace lauv::bridge
