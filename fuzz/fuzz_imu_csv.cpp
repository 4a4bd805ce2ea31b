// Fuzz the streaming imu.csv reader: every input either parses or raises io::InputError, and
// the samples it yields, written by ImuCsvWriter, read back identical (what handkin writes,
// handkin reads).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "handkin/io/errors.h"
#include "handkin/io/imu_csv.h"

namespace {

void quiet(const std::string&) {}

bool same(const handkin::ImuSample& a, const handkin::ImuSample& b) {
  return a.t_ns == b.t_ns && a.sensor == b.sensor && a.has_gyr == b.has_gyr &&
         a.has_acc == b.has_acc && a.has_mag == b.has_mag &&
         (!a.has_gyr || a.gyr_rad_s == b.gyr_rad_s) && (!a.has_acc || a.acc_m_s2 == b.acc_m_s2) &&
         (!a.has_mag || a.mag_ut == b.mag_ut);
}

[[noreturn]] void fail(const char* what, std::size_t row) {
  std::fprintf(stderr, "fuzz_imu_csv: round trip: %s at sample %zu\n", what, row);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  handkin::io::set_warning_sink(&quiet);
  std::vector<handkin::ImuSample> samples;
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    handkin::io::ImuCsvReader reader(in, "<fuzz>");
    handkin::ImuSample s;
    while (reader.next(s)) samples.push_back(s);
  } catch (const handkin::io::InputError&) {
    return 0;
  }
  std::ostringstream out;
  {
    handkin::io::ImuCsvWriter writer(out);
    for (const handkin::ImuSample& s : samples) writer.write(s);
    writer.flush();
  }
  // An InputError here escapes: the reader rejected what the writer wrote.
  std::istringstream again(out.str());
  handkin::io::ImuCsvReader reader(again, "<fuzz round trip>");
  handkin::ImuSample s;
  std::size_t i = 0;
  while (reader.next(s)) {
    if (i >= samples.size()) fail("more samples than written", i);
    if (!same(s, samples[i])) fail("a sample differs", i);
    ++i;
  }
  if (i != samples.size()) fail("fewer samples than written", i);
  return 0;
}
