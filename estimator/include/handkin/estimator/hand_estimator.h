// The online estimator of a whole hand: the absolute hand filter (hand_filter.h, paper eq. 33)
// and one FingerFilter per finger and thumb (finger_filter.h), behind one incremental API.
//
// Data flow. Samples (imu.csv rows, SPEC §3: one sensor at one instant, IMU axes) are pushed in
// time order. Rows with the same timestamp form one instant; an instant is processed when a later
// timestamp arrives (or at finish()), so every filter sees all sensors of an instant together.
// Per instant:
//  1. sensor-to-segment: each reading is moved into its segment's axes with the model's
//     q_seg_imu, after the model's intrinsics (gyroscope bias, accelerometer bias, magnetometer
//     hard and soft iron) are removed; gyroscope clipping is detected on the raw reading (any
//     axis at (1 - clip_margin) of the range of recording.yaml gyr_range_dps, else
//     EstimatorParams::default_gyr_range_dps);
//  2. the hand filter gets the hand IMU's raw sample;
//  3. each finger filter steps with its four sensors (hand + three segments). A finger is
//     estimated once all four have delivered gyroscope and accelerometer at one instant;
//  4. when the instant has a hand gyroscope sample, one estimate row is ready (SPEC §5).
// The six filters are independent of each other (the fingers need no absolute orientation).
//
// Faults during a run (docs/estimator.md "Faults"). Per sensor the time of its last gyroscope
// sample is kept. A sensor whose gyroscope has been silent for longer than
// EstimatorParams::sensor_timeout_s (the silence still going on, or just ended) restarts the
// filters that use it: a finger's segment sensor its finger; the hand IMU the hand filter and
// every finger. A restarted finger reports valid = 0 and empty cells (as an absent finger) until
// all four of its sensors deliver gyroscope and accelerometer at one instant again; it then
// re-initialises from the accelerometers (the state of before the silence says nothing of the
// pose after it) but keeps its gyroscope-bias estimates, their variances grown by the bias random
// walk over the silence. A restarted hand filter re-initialises from the next samples (tilt from
// the accelerometer, heading from the magnetometer) and keeps its bias estimate and position.
// While the hand IMU is silent there are no estimate rows (one row per hand gyroscope sample).
// A gap in the timestamps of all sensors longer than the timeout is the same for every sensor:
// every filter restarts after it, so no step is ever integrated over more than the timeout (the
// filters' own max_dt_s bounds the rest). Each silence, return and gap is named in one
// io::warn message. The bookkeeping costs a few comparisons per instant.
// A stuck gyroscope (its three axes holding one value for 0.25 s while the chip's accelerometer
// shows it turning otherwise, by more than 30°) is named in a warning and its samples are dropped
// until its reading changes: to the filters it is a silent sensor. An accelerometer holding one
// value while the gyroscope turns the chip by more than 30°, or reading no gravity (|a| < 2
// m/s²) for 0.25 s, is named and its readings are dropped. A finger chip frozen whole (both
// holding) while the chips next to it (or the hand) turn against it by more than 30° is named
// and silent likewise. A finger whose interphalangeal abduction or pronation, or MCP pronation,
// stays beyond 35° for 1 s has left the joint model (a fault no check saw): named, and
// restarted; the same angles over 8° RMS in 10 s name a glove or model that does not fit.
//
// Outputs (SPEC §2, §5): q_H_segment per segment, joint angles (R_neutral^T R_parent_child as
// Z-X-Y Cardan angles, degrees), fingertips by forward kinematics (model/kinematics.h, mm in H),
// q_G_H = q_G_imu * q_H_imu^-1 and the hand position (m in G) while the hand filter says it is
// valid.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "handkin/estimator/finger_filter.h"
#include "handkin/estimator/hand_filter.h"
#include "handkin/io/imu_sample.h"
#include "handkin/model/hand_model.h"

namespace handkin {

/// All tunables of the estimator (configs/estimator.yaml; estimator_params.h reads it).
struct EstimatorParams {
  FingerFilterParams finger;
  HandFilterParams hand;
  /// Gyroscope full scale when recording.yaml has no gyr_range_dps, deg/s (the paper's
  /// LSM330DLC at 2000 deg/s); <= 0 disables clipping detection for such recordings.
  double default_gyr_range_dps = 2000.0;
  /// A sensor whose gyroscope has delivered no sample for longer than this counts as silent and
  /// restarts the filters that use it (see the header comment), s; > 0. Also the longest gap in
  /// the timestamps that the filters bridge by integration.
  double sensor_timeout_s = 0.1;
};

/// What the estimator needs to know of the recording (recording.yaml).
struct RecordingInfo {
  std::optional<double> gyr_range_dps;
};

struct FingerEstimate {
  bool valid = false;  ///< the finger filter is initialised
  std::array<Quatd, 3> q_H_seg{Quatd::Identity(), Quatd::Identity(), Quatd::Identity()};
  /// Per joint (flex, abd, pro), deg.
  std::array<Vec3d, 3> angles_deg{Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero()};
  Vec3d tip_mm = Vec3d::Zero();  ///< fingertip in H, mm
  int acc_accepted = 0;          ///< accelerometer pairs accepted at this instant
  int acc_rejected = 0;          ///< ... rejected by a gate
  bool mag_used = false;         ///< a magnetometer pair was at hand at this instant
  bool mag_rejected = false;     ///< ... and was rejected by a gate
  bool gyr_clipped = false;      ///< a gyroscope of the finger clipped at this instant
};

/// One row of the estimates (SPEC §5).
struct HandEstimate {
  std::int64_t t_ns = 0;
  bool hand_valid = false;  ///< the hand filter is initialised
  Quatd q_G_H = Quatd::Identity();
  bool position_valid = false;
  Vec3d p_G_m = Vec3d::Zero();  ///< H origin in G, m
  bool hand_mag_rejected = false;
  bool hand_at_rest = false;
  std::array<FingerEstimate, kNumFingers> fingers{};
};

/// Everything that evolves: set_state(state()) resumes a run exactly (also mid-instant).
struct HandEstimatorState {
  std::array<std::optional<FingerFilterState>, kNumFingers> fingers{};
  HandFilterState hand;
  bool have_time = false;
  std::int64_t t_last_ns = 0;  ///< timestamp of the instant being collected
  /// The instant being collected: raw samples by sensor.
  std::array<ImuSample, kNumSensors> pending{};
  std::array<bool, kNumSensors> pending_has{};
  /// Estimates ready but not yet popped (ring buffer).
  std::vector<HandEstimate> ready;
  std::size_t ready_head = 0, ready_count = 0;
  std::uint32_t unknown_sensors_warned = 0;  ///< bit per sensor not in the model (warned once)

  // --- fault bookkeeping (silent sensors, gaps) ---
  bool have_instant = false;                            ///< an instant has been processed
  std::int64_t t_prev_instant_ns = 0;                   ///< time of the last processed instant
  std::array<std::int64_t, kNumSensors> last_gyr_ns{};  ///< last gyroscope sample per sensor
  std::uint32_t gyr_seen = 0;        ///< bit per sensor: a gyroscope sample was seen
  std::uint32_t silent = 0;          ///< bit per sensor: silent (warned), not yet back
  std::uint32_t fault_warnings = 0;  ///< gap and silence warnings given (the first 20 are)
  /// What a restarted filter keeps until it has re-initialised.
  struct Carry {
    bool pending = false;
    std::int64_t t_lost_ns = 0;  ///< time of the filter's last step before the restart
    /// finger: per sensor; hand: [0] (each given a value: `{}` leaves Eigen vectors unset)
    std::array<Vec3d, kFingerSensors> bias_rad_s = {Vec3d::Zero(), Vec3d::Zero(), Vec3d::Zero(),
                                                    Vec3d::Zero()};
    Eigen::Matrix<double, 3 * kFingerSensors, 3 * kFingerSensors> P_bias =
        Eigen::Matrix<double, 3 * kFingerSensors, 3 * kFingerSensors>::Zero();
    Vec3d p_G_m = Vec3d::Zero();  ///< hand: position
  };
  std::array<Carry, kNumFingers> finger_carry{};
  Carry hand_carry;
  bool carry_pending = false;        ///< a carry above is pending
  std::int64_t finger_restarts = 0;  ///< filters restarted after a silence or gap (totals)
  std::int64_t hand_restarts = 0;
  std::int64_t gaps = 0;  ///< gaps in the timestamps of all sensors longer than the timeout
  /// Per sensor: the gyroscope's reading held since t_start_ns (stuck-chip detection, see
  /// HandEstimator::push).
  struct HeldGyro {
    bool active = false;  ///< a gyroscope reading has been seen
    Vec3d value = Vec3d::Zero();
    std::int64_t t_start_ns = 0;
    std::int64_t t_last_ns = 0;  ///< the last gyroscope sample's time
    bool have_a0 = false;        ///< an accelerometer reading near g since t_start_ns
    Vec3d a0 = Vec3d::Zero();
    std::int64_t t_a0_ns = 0;
    /// For a finger sensor: how far the chips next to it in the chain (the hand for a first
    /// segment) turned against it since t_start_ns, at least (the integral of | |w_next| -
    /// |value| |, a lower bound of the rate of the joint between them), summed over them.
    double turned_against_rad = 0.0;
    bool stuck = false;  ///< flagged: its gyroscope samples are dropped until the value changes
  };
  std::array<HeldGyro, kNumSensors> held{};
  /// Per sensor: the accelerometer's reading held since t_start_ns and how far the gyroscope
  /// has turned the chip since (stuck-chip detection).
  struct HeldAcc {
    bool active = false;
    Vec3d value = Vec3d::Zero();
    std::int64_t t_start_ns = 0;
    std::int64_t t_last_ns = 0;
    double turned_rad = 0.0;
    bool stuck = false;  ///< flagged: its accelerometer samples are dropped until they change
  };
  std::array<HeldAcc, kNumSensors> held_acc{};
  /// Per sensor: the accelerometer reading no gravity since since_ns (warned once).
  struct NoGravity {
    bool active = false;
    std::int64_t since_ns = 0;
    bool warned = false;
  };
  std::array<NoGravity, kNumSensors> no_gravity{};
  std::uint32_t acc_gravity_seen = 0;  ///< bit per sensor: an accelerometer reading of >= 2 m/s²
  /// Per finger: not initialised since since_ns although its sensors deliver (warned once).
  struct Unpaired {
    bool waiting = false;
    std::int64_t since_ns = 0;
    bool warned = false;
  };
  std::array<Unpaired, kNumFingers> unpaired{};
  /// Per finger: a constrained joint angle far from the joint model since since_ns (a filter
  /// that has left the model; see HandEstimator::off_model_check_).
  struct OffModel {
    bool active = false;
    std::int64_t since_ns = 0;
    /// The constrained angles' mean square over the valid rows since block_start_ns (deg²).
    double sum_sq_deg2 = 0.0;
    std::int64_t rows = 0;
    std::int64_t block_start_ns = 0;
    bool misfit_warned = false;  ///< the block RMS warning, once per finger
  };
  std::array<OffModel, kNumFingers> off_model{};
  std::int64_t off_model_restarts = 0;  ///< fingers restarted because they left the joint model
  /// The hand gyroscope's rate over its first samples (timestamps in the wrong unit).
  int rate_count = 0;
  std::int64_t rate_first_ns = 0;
  bool rate_checked = false;
};

class HandEstimator {
 public:
  /// Throws std::invalid_argument for a model that fails validate().
  HandEstimator(const HandModel& model, const EstimatorParams& params,
                const RecordingInfo& info = {});

  /// One raw sample, time-ordered. Throws std::invalid_argument when time goes backwards or a
  /// channel of a sensor appears twice at one instant. Samples of sensors the model does not
  /// have are ignored (one warning per sensor through io::warn).
  void push(const ImuSample& s);
  /// End of input: processes the last instant.
  void finish();
  /// The next ready estimate (in time order); false when none is ready.
  bool pop(HandEstimate* out);
  std::size_t ready() const { return s_.ready_count; }

  /// Column names of the estimates table (without timestamp_ns): SPEC §3/§5 names for the
  /// hand and the model's fingers, then the diagnostic columns.
  const std::vector<std::string>& columns() const { return columns_; }
  /// The values of an estimate in columns() order (NaN = empty cell); out has columns().size().
  void values(const HandEstimate& e, double* out) const;

  HandEstimatorState state() const;
  void set_state(const HandEstimatorState& state);

  const HandModel& model() const { return model_; }
  /// The filter of a finger (nullptr when the model has no such finger).
  const FingerFilter* finger_filter(Finger f) const;
  const HandFilter& hand_filter() const { return hand_; }
  /// Fault counters: finger and hand filter restarts, gaps of all sensors (since the start).
  std::int64_t finger_restarts() const { return s_.finger_restarts; }
  /// Of those, the restarts of fingers that had left the joint model (off_model_check_).
  std::int64_t off_model_restarts() const { return s_.off_model_restarts; }
  std::int64_t hand_restarts() const { return s_.hand_restarts; }
  std::int64_t gaps() const { return s_.gaps; }

 private:
  void process_instant_();
  /// Silence and gap bookkeeping of the instant at t (before the filters step): restarts the
  /// filters whose sensors were silent longer than the timeout.
  void check_silence_(std::int64_t t);
  void fault_warn_(const std::string& message);
  /// A gyroscope sample: how far its chip turned against the chips next to it in the chain that
  /// hold their gyroscope reading (frozen-chip detection).
  void neighbours_turn_(const ImuSample& s);
  /// Stuck-gyroscope bookkeeping of a pushed sample; true when its gyroscope reading is to be
  /// dropped (the chip is flagged stuck, or frozen whole).
  bool stuck_gyroscope_(const ImuSample& s);
  /// Stuck or dead accelerometer bookkeeping of a pushed sample; true when its accelerometer
  /// reading is to be dropped.
  bool faulty_accelerometer_(const ImuSample& s);
  /// After finger f stepped at t: a finger that stays uninitialised although its sensors deliver
  /// is named once.
  void unpaired_check_(int f, std::int64_t t);
  /// After finger f's estimate at t: a finger whose interphalangeal abduction or pronation, or
  /// MCP pronation, stays far beyond what the joint constraints allow has diverged (a sensor
  /// fault the checks above did not see, or a model that does not fit): named, and the finger
  /// restarts from its accelerometers, with the model's gyroscope biases. Over blocks of 10 s,
  /// the same angles' RMS far above a working glove's names a glove or model that does not fit
  /// (swapped sensors, another subject's model), once per finger.
  void off_model_check_(int f, const std::array<Vec3d, 3>& angles_deg, std::int64_t t);
  void misfit_check_(int f, double mean_sq_deg2, std::int64_t t);
  /// The hand gyroscope's sample at t, until its rate has been checked once.
  void check_rate_(std::int64_t t);
  void restart_finger_(int f);
  void restart_hand_();
  /// After the filters stepped: a restarted filter that has re-initialised gets its carry.
  void apply_carry_();
  void emit_(std::int64_t t_ns);

  HandModel model_;
  EstimatorParams params_;
  double clip_threshold_rad_s_ = 0.0;                     ///< 0: no clipping detection
  std::int64_t timeout_ns_ = 0;                           ///< sensor_timeout_s in ns
  std::array<std::uint32_t, kNumFingers> finger_mask_{};  ///< sensor bits of each finger
  std::array<Mat3d, kNumSensors> R_seg_imu_{};
  std::array<ImuIntrinsics, kNumSensors> intr_{};
  std::array<bool, kNumSensors> in_model_{};
  std::array<std::optional<FingerFilter>, kNumFingers> fingers_{};
  HandFilter hand_;
  Quatd q_H_imu_hand_ = Quatd::Identity();
  std::vector<std::string> columns_;
  HandEstimatorState s_;  ///< (fingers/hand kept in the filters; copied in state())
};

/// `handkin run`: estimates of a recording folder (or '-' for imu.csv rows on standard input)
/// into an estimates CSV (or '-' for standard output; rows are flushed one by one when the
/// input is standard input, so the latency is bounded by one sample period). Files are written
/// atomically. Bad input throws io::InputError naming the file and line. End of input processes
/// the last instant and writes its row. Standard output closed by its reader (EPIPE, e.g.
/// `| head`; the caller ignores SIGPIPE) stops the run cleanly: no more input is read, nothing
/// is thrown. Any other failure to write standard output throws io::InputError ("<stdout>").
void run_recording(const HandModel& model, const EstimatorParams& params,
                   const std::filesystem::path& rec_dir_or_dash,
                   const std::filesystem::path& out_csv_or_dash);

}  // namespace handkin

/// The same names under handkin::estimator (the namespace eval/ uses).
namespace handkin::estimator {
using ::handkin::EstimatorParams;
using ::handkin::HandEstimate;
using ::handkin::HandEstimator;
using ::handkin::RecordingInfo;
using ::handkin::run_recording;
}  // namespace handkin::estimator
