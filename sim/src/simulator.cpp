// simulate(): samples a Scenario with the glove's sensors (SPEC §9).
#include "handkin/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "handkin/io/errors.h"
#include "handkin/sim/scenario.h"
#include "random.h"

namespace handkin::sim {
namespace {

/// The fixed errors of one chip (drawn once per sensor from the seed).
struct ChipErrors {
  Mat3d C_gyr = Mat3d::Identity();  ///< scale factor and misalignment: gyr = C omega + b
  Mat3d C_acc = Mat3d::Identity();
  Vec3d b_gyr = Vec3d::Zero();      ///< turn-on bias, rad/s
  Vec3d b_acc = Vec3d::Zero();      ///< m/s^2
  Mat3d D_mag = Mat3d::Identity();  ///< soft iron: raw = D B + h
  Vec3d h_mag = Vec3d::Zero();      ///< hard iron, uT
};

Mat3d scale_misalignment(Gauss& g, double scale_sd, double mis_sd) {
  Mat3d C = Mat3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C(i, j) += (i == j ? scale_sd : mis_sd) * g.truncated(3.0);
  return C;
}

ChipErrors draw_chip(std::uint64_t seed, std::uint32_t trial, SensorId id, const SensorPreset& p) {
  std::mt19937_64 rng = make_rng(seed, Stream::kIntrinsics, static_cast<std::uint32_t>(id));
  Gauss g(rng);
  ChipErrors e;
  e.C_gyr = scale_misalignment(g, p.gyr_scale_sd, p.gyr_misalignment_sd);
  e.C_acc = scale_misalignment(g, p.acc_scale_sd, p.acc_misalignment_sd);
  Mat3d S = Mat3d::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) S(i, j) = S(j, i) = p.mag_soft_iron_sd * g.truncated(3.0);
  e.D_mag = Mat3d::Identity() + S;
  e.h_mag = g.vec() * p.mag_hard_iron_sd_ut;
  // Turn-on biases change from one power-up (trial) to the next.
  std::mt19937_64 rng_b =
      make_rng(seed, Stream::kTurnOnBias, static_cast<std::uint32_t>(id), trial);
  Gauss gb(rng_b);
  e.b_gyr = gb.vec() * p.gyr_bias_sd;
  e.b_acc = gb.vec() * p.acc_bias_sd;
  return e;
}

/// Values are written on a decimal grid far below every noise and tolerance (`kGrid*`), so that
/// the shortest round-trip text of a number is short (smaller files); in memory they are the
/// same.
/// `per_unit` is the grid's inverse step (a power of ten, exact in double, so the division gives
/// the double nearest to the short decimal); + 0.0 turns -0 into 0.
double on_grid(double v, double per_unit) { return std::round(v * per_unit) / per_unit + 0.0; }
constexpr double kGridGyr = 1e10;   // steps per rad/s
constexpr double kGridAcc = 1e8;    // per m/s^2
constexpr double kGridMag = 1e8;    // per uT
constexpr double kGridQuat = 1e11;  // per quaternion unit
constexpr double kGridDeg = 1e9;    // per deg
constexpr double kGridMm = 1e8;     // per mm
constexpr double kGridM = 1e11;     // per m

/// Quantise to the LSB (when lsb > 0), clip to +-range, per axis, then put on the output grid.
Vec3d digitise(const Vec3d& v, double lsb, double range, double grid) {
  Vec3d out;
  for (int i = 0; i < 3; ++i) {
    double x = lsb > 0.0 ? std::round(v[i] / lsb) * lsb : v[i];
    out[i] = on_grid(std::clamp(x, -range, range), grid);
  }
  return out;
}

std::vector<std::string> reference_columns(unsigned fingers) {
  std::vector<std::string> cols = {"hand_qw",   "hand_qx",   "hand_qy",  "hand_qz",
                                   "hand_px_m", "hand_py_m", "hand_pz_m"};
  for (Finger f : kAllFingers) {
    if (!(fingers & (1u << static_cast<int>(f)))) continue;
    const std::string fn(finger_name(f));
    for (const char* a : {"x", "y", "z"}) cols.push_back(fn + "_tip_" + a + "_mm");
    for (int k = 0; k < kSegmentsPerFinger; ++k)
      for (const char* a : {"flex", "abd", "pro"})
        cols.push_back(joint_name(f, k) + "_" + a + "_deg");
    for (int k = 0; k < kSegmentsPerFinger; ++k)
      for (const char* a : {"qw", "qx", "qy", "qz"}) cols.push_back(segment_name(f, k) + "_" + a);
  }
  return cols;
}

void put_quat(std::vector<double>& row, std::size_t& c, const Quatd& q_in) {
  const Quatd q = canonical(q_in);
  row[c++] = on_grid(q.w(), kGridQuat);
  row[c++] = on_grid(q.x(), kGridQuat);
  row[c++] = on_grid(q.y(), kGridQuat);
  row[c++] = on_grid(q.z(), kGridQuat);
}

/// Collects the whole recording in memory.
class MemorySink final : public SimSink {
 public:
  explicit MemorySink(SimRecording& rec) : rec_(rec) {}
  void begin(const io::RecordingMeta& meta, const HandModel& truth,
             const std::vector<std::string>& reference_columns, std::int64_t steps,
             std::size_t sensors) override {
    rec_.meta = meta;
    rec_.truth = truth;
    rec_.reference.columns = reference_columns;
    rec_.reference.data.assign(reference_columns.size(), {});
    const auto n = static_cast<std::size_t>(steps);
    for (auto& c : rec_.reference.data) c.reserve(n);
    rec_.reference.t_ns.reserve(n);
    rec_.samples.reserve(n * sensors);
  }
  void reference_row(std::int64_t t_ns, const double* values) override {
    rec_.reference.t_ns.push_back(t_ns);
    for (std::size_t c = 0; c < rec_.reference.data.size(); ++c)
      rec_.reference.data[c].push_back(values[c]);
  }
  void sample(const ImuSample& s) override { rec_.samples.push_back(s); }

 private:
  SimRecording& rec_;
};

std::string describe(const SimOptions& o) {
  std::ostringstream os;
  os << "handkin simulate --protocol " << o.protocol << " --seed " << o.seed << " --side "
     << side_name(o.side);
  if (o.fingers != 0x1f) {
    os << " --fingers ";
    bool first = true;
    for (Finger f : kAllFingers)
      if (o.fingers & (1u << static_cast<int>(f))) {
        os << (first ? "" : ",") << finger_name(f);
        first = false;
      }
  }
  if (o.trial != 0) os << " --trial " << o.trial;
  if (o.duration_s) os << " --duration-s " << *o.duration_s;
  if (o.magnetic_disturbance) os << " --magnetic-disturbance";
  if (!o.sensor_errors) os << " --no-noise";
  if (o.ideal_joints) os << " --ideal-joints";
  return os.str();
}

}  // namespace

SimRecording simulate(const SimOptions& options) {
  SimRecording rec;
  MemorySink sink(rec);
  simulate(options, sink);
  return rec;
}

void simulate(const SimOptions& options, SimSink& sink) {
  const Scenario scenario(options);
  const SensorPreset& p = scenario.sensor_preset();
  const bool err = options.sensor_errors;
  const std::vector<SensorId>& ids = scenario.sensors();

  HandModel truth = truth_model(scenario.hand(), options.fingers);
  io::RecordingMeta meta;
  meta.side = options.side;
  meta.protocol = options.protocol;
  meta.subject = truth.subject;
  meta.description = "simulated: " + describe(options);
  meta.gyr_range_dps = p.gyr_range_dps;
  meta.acc_range_g = p.acc_range_g;
  meta.phases = scenario.phases();

  std::array<ChipErrors, kNumSensors> chips{};
  for (SensorId id : ids) {
    if (err) chips[id] = draw_chip(options.seed, options.trial, id, p);
    ImuIntrinsics in;
    in.gyr_bias_rad_s = chips[id].b_gyr;
    in.acc_bias_m_s2 = chips[id].b_acc;
    in.gyr_scale_misalignment = chips[id].C_gyr.inverse();
    in.acc_scale_misalignment = chips[id].C_acc.inverse();
    if (scenario.has_magnetometer(id)) {
      in.mag_hard_iron_ut = chips[id].h_mag;
      in.mag_soft_iron = chips[id].D_mag.inverse();
    }
    truth.intrinsics[id] = in;
  }
  if (err) {
    ImuNoise n;
    n.gyroscope_noise_density = p.gyr_noise_density;
    n.gyroscope_random_walk = p.gyr_random_walk;
    n.accelerometer_noise_density = p.acc_noise_density;
    n.accelerometer_random_walk = p.acc_random_walk;
    truth.imu_noise = n;
  }

  const std::int64_t dt_ns = std::llround(1e9 / p.gyr_rate_hz);
  const double dt = 1e-9 * static_cast<double>(dt_ns);
  const int acc_every = static_cast<int>(std::lround(p.gyr_rate_hz / p.acc_mag_rate_hz));
  const double dt_acc = acc_every * dt;
  const std::int64_t n =
      static_cast<std::int64_t>(std::floor(scenario.duration_s() / dt + 1e-9)) + 1;
  const std::int64_t t0_ns = 1'000'000'000;  // the clock does not start at 0
  const double gyr_range = p.gyr_range_dps * kRadPerDeg;
  const double gyr_lsb = err ? p.gyr_lsb_dps * kRadPerDeg : 0.0;
  const double acc_range = p.acc_range_g * p.gravity_m_s2;
  const double acc_lsb = err ? p.acc_lsb_m_s2 : 0.0;
  const double mag_lsb = err ? p.mag_lsb_ut : 0.0;

  std::array<std::mt19937_64, kNumSensors> noise_rng;
  for (SensorId id : ids) noise_rng[id] = make_rng(options.seed, Stream::kNoise, id, options.trial);
  std::mt19937_64 clock_rng = make_rng(options.seed, Stream::kClock, 0, options.trial);
  Gauss clock(clock_rng);
  std::array<Vec3d, kNumSensors> b_gyr{}, b_acc{};
  for (SensorId id : ids) {
    b_gyr[id] = chips[id].b_gyr;
    b_acc[id] = chips[id].b_acc;
  }

  const std::vector<std::string> cols = reference_columns(options.fingers);
  sink.begin(meta, truth, cols, n, ids.size());
  std::vector<double> row(cols.size());

  std::array<Vec3d, kNumSensors> omega{}, force{};
  for (std::int64_t k = 0; k < n; ++k) {
    const double t = k * dt;
    const bool acc_instant = k % acc_every == 0;
    std::int64_t t_ns = t0_ns + k * dt_ns;
    if (err && k > 0) {  // the first sample defines time 0 of the phases
      const double jitter = p.timestamp_jitter_sd_s * clock.truncated(3.0);
      t_ns += static_cast<std::int64_t>(std::llround(jitter * 1e9));
    }
    const HandState s = scenario.state(t);
    scenario.imu_rates(t, omega, force, acc_instant);

    // Reference row.
    std::size_t c = 0;
    put_quat(row, c, s.q_G_H);
    for (int i = 0; i < 3; ++i) row[c++] = on_grid(s.p_G_H_m[i], kGridM);
    for (Finger f : kAllFingers) {
      if (!(options.fingers & (1u << static_cast<int>(f)))) continue;
      const auto& fs = s.fingers[static_cast<int>(f)];
      for (int i = 0; i < 3; ++i) row[c++] = on_grid(fs.p_H_origin_mm[3][i], kGridMm);
      for (int j = 0; j < kSegmentsPerFinger; ++j)
        for (int i = 0; i < 3; ++i) row[c++] = on_grid(fs.angles_rad[j][i] * kDegPerRad, kGridDeg);
      for (int j = 0; j < kSegmentsPerFinger; ++j) put_quat(row, c, fs.q_H_seg[j]);
    }
    sink.reference_row(t_ns, row.data());

    // Sensor rows, in sensor order.
    for (SensorId id : ids) {
      ImuSample smp;
      smp.t_ns = t_ns;
      smp.sensor = id;
      smp.has_gyr = true;
      Gauss g(noise_rng[id]);
      Vec3d w = omega[id];
      if (err) {
        w = chips[id].C_gyr * w + b_gyr[id] + g.vec() * (p.gyr_noise_density / std::sqrt(dt));
        b_gyr[id] += g.vec() * (p.gyr_random_walk * std::sqrt(dt));
      }
      smp.gyr_rad_s = digitise(w, gyr_lsb, gyr_range, kGridGyr);
      if (acc_instant) {
        smp.has_acc = true;
        Vec3d f = force[id];
        if (err) {
          f = chips[id].C_acc * f + b_acc[id] + g.vec() * (p.acc_noise_density / std::sqrt(dt_acc));
          b_acc[id] += g.vec() * (p.acc_random_walk * std::sqrt(dt_acc));
        }
        smp.acc_m_s2 = digitise(f, acc_lsb, acc_range, kGridAcc);
        if (scenario.has_magnetometer(id)) {
          smp.has_mag = true;
          Vec3d m = s.q_G_imu[id].conjugate() * scenario.field_G_ut(s.p_G_imu_m[id], t);
          if (err) m = chips[id].D_mag * m + chips[id].h_mag + g.vec() * p.mag_noise_sd_ut;
          smp.mag_ut = digitise(m, mag_lsb, p.mag_range_ut, kGridMag);
        }
      }
      sink.sample(smp);
    }
  }
}

}  // namespace handkin::sim
