// One row of imu.csv (SPEC §3): one sensor at one sampling instant, in the IMU's own axes.
#pragma once

#include <cstdint>

#include "handkin/model/names.h"
#include "handkin/model/rotation.h"

namespace handkin {

/// Timestamps are within ±2^62 ns (±146 years of the clock's zero), so that the difference of
/// any two fits in int64 (imu.csv rows beyond it are an input error).
constexpr std::int64_t kMaxAbsTimestampNs = std::int64_t{1} << 62;

struct ImuSample {
  std::int64_t t_ns = 0;  ///< shared clock, nanoseconds
  SensorId sensor = kHandSensor;
  bool has_gyr = false;  ///< a channel is absent when its cells are empty
  bool has_acc = false;
  bool has_mag = false;
  Vec3d gyr_rad_s = Vec3d::Zero();  ///< angular velocity of the IMU w.r.t. G, in IMU axes
  Vec3d acc_m_s2 = Vec3d::Zero();   ///< specific force in IMU axes (+9.81 up at rest)
  Vec3d mag_ut = Vec3d::Zero();     ///< magnetic field in IMU axes, µT
};

}  // namespace handkin
