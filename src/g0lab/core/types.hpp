// Basic numeric types shared by every stage. SI units everywhere inside the code.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace g0lab {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

constexpr double pi = 3.14159265358979323846;

} // namespace g0lab
