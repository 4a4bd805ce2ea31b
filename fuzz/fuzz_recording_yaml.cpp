// Fuzz the recording.yaml reader: every input either parses or raises io::InputError, and what
// it read, written by recording_meta_to_yaml, reads back identical.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "handkin/io/errors.h"
#include "handkin/io/recording.h"

namespace {

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
bool same(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

bool same(const handkin::io::RecordingMeta& a, const handkin::io::RecordingMeta& b) {
  if (a.format != b.format || a.side != b.side || a.protocol != b.protocol ||
      a.subject != b.subject || a.description != b.description ||
      !same(a.gyr_range_dps, b.gyr_range_dps) || !same(a.acc_range_g, b.acc_range_g) ||
      a.phases.size() != b.phases.size())
    return false;
  for (std::size_t i = 0; i < a.phases.size(); ++i)
    if (a.phases[i].label != b.phases[i].label || !same(a.phases[i].start_s, b.phases[i].start_s) ||
        !same(a.phases[i].end_s, b.phases[i].end_s))
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  handkin::io::RecordingMeta meta;
  try {
    meta = handkin::io::parse_recording_meta(std::string(reinterpret_cast<const char*>(data), size),
                                             "<fuzz>");
  } catch (const handkin::io::InputError&) {
    return 0;
  }
  // An InputError here escapes: the reader rejected what the writer wrote.
  const std::string yaml = handkin::io::recording_meta_to_yaml(meta);
  if (!same(handkin::io::parse_recording_meta(yaml, "<fuzz round trip>"), meta)) {
    std::fprintf(stderr, "fuzz_recording_yaml: round trip differs; written:\n%s", yaml.c_str());
    std::abort();
  }
  return 0;
}
