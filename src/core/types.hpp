#pragma once
// Basic numeric types shared by every module. All quantities inside the program are SI.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <numbers>

namespace ob {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

inline constexpr double pi = std::numbers::pi;

/// Stable particle identifier. Distinct from the storage index, which may change when the store is
/// reordered for memory locality; ids never change during a run.
using ParticleId = std::uint32_t;

/// Index of a material in the material table.
using MaterialIndex = std::uint16_t;

}  // namespace ob
