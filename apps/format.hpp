#pragma once
/// Small helpers shared by the app layer: number formatting, poses, JSON fields, wall time.
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/fixed.hpp"
#include "common/geometry.hpp"
#include "common/json_fields.hpp"

namespace mineloop::app {

using mineloop::fixed;

/// The shortest text that reads back as v, with ".0" on whole numbers ("0.85", "180.0").
std::string shortest(double v);

/// Median of the values (0 when empty).
double median(std::vector<double> v);

using mineloop::poseFromXyzRpy;
using mineloop::rpy;

/// {x, y, z, roll, pitch, yaw} of a pose [m, rad].
nlohmann::json poseJson(const Eigen::Isometry3d& T);

using mineloop::jsonField;
using mineloop::jsonNumber;
using mineloop::jsonString;
using mineloop::parseJson;

}  // namespace mineloop::app
