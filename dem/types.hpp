// Basic vector types used throughout dem/ (Eigen, no deal.II).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bg::dem {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
}  // namespace bg::dem
