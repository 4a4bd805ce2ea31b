// Reading recording folders (kept apart from the in-memory fit so that programs fitting
// simulated data need no file readers).
#include <filesystem>
#include <set>
#include <system_error>

#include "handkin/calib/calibration.h"
#include "handkin/calib/data.h"
#include "handkin/io/errors.h"
#include "handkin/io/imu_csv.h"
#include "handkin/io/recording.h"

namespace handkin::calib {

CalibRecording load_recording(const std::filesystem::path& dir, const DataOptions& options) {
  const io::RecordingFiles files = io::find_recording(dir);
  const io::RecordingMeta meta = io::read_recording_meta(files.recording_yaml);
  std::vector<ImuSample> samples;
  io::ImuCsvReader reader(files.imu);
  ImuSample s;
  while (reader.next(s)) samples.push_back(s);
  return make_recording(meta, samples, dir.string(), options);
}

namespace {

/// Two recordings with the same raw samples (every sensor's channels, times and values).
bool same_samples(const CalibRecording& a, const CalibRecording& b) {
  for (SensorId s = 0; s < kNumSensors; ++s)
    for (auto ch : {&RawSensor::gyr, &RawSensor::acc, &RawSensor::mag}) {
      const RawChannel &x = a.raw[s].*ch, &y = b.raw[s].*ch;
      if (x.t_s != y.t_s || x.v.size() != y.v.size()) return false;
      for (std::size_t i = 0; i < x.v.size(); ++i)
        if (x.v[i] != y.v[i]) return false;
    }
  return true;
}

}  // namespace

HandModel fit(const std::vector<std::filesystem::path>& recording_dirs, const FitOptions& options) {
  // The same folder twice would count its samples twice (weights, the verdicts' sds).
  std::set<std::filesystem::path> seen;
  for (const auto& d : recording_dirs) {
    std::error_code ec;
    std::filesystem::path key = std::filesystem::weakly_canonical(d, ec);
    if (ec) key = d.lexically_normal();
    if (!seen.insert(key).second)
      throw io::InputError(d.string(), 0, "",
                           d.string() + ": given twice, expected each recording folder once");
  }
  std::vector<CalibRecording> recs;
  recs.reserve(recording_dirs.size());
  for (const auto& d : recording_dirs) recs.push_back(load_recording(d, options.data));
  // A copy of a recording in another folder counts the same way: the same samples twice.
  for (std::size_t a = 0; a < recs.size(); ++a)
    for (std::size_t b = a + 1; b < recs.size(); ++b)
      if (same_samples(recs[a], recs[b]))
        throw io::InputError(recs[b].name, 0, "",
                             recs[b].name + ": the same samples as " + recs[a].name +
                                 " (a copy?), expected each recording once");
  return fit(recs, options);
}

}  // namespace handkin::calib
