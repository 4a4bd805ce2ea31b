// Simulated calibration recordings for the calibration's tests (sensor errors, non-ideal joints,
// SPEC §7 `calibration`): as recorded, and with some of recording.yaml's phases removed, as a
// recording whose phases are unlabelled.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>

#include "handkin/calib/data.h"
#include "handkin/sim/simulator.h"

namespace handkin::calib::testing {

struct SimulatedCalibration {
  sim::SimRecording sim;
  CalibRecording labelled;    ///< with every phase the simulator labels
  CalibRecording unlabelled;  ///< without the phases `drop` selects
};

/// The calibration of subject `seed`; `drop` selects the phases the unlabelled copy goes without.
inline SimulatedCalibration simulated_calibration(
    int seed, const std::function<bool(const io::Phase&)>& drop) {
  sim::SimOptions so;
  so.protocol = "calibration";
  so.seed = static_cast<std::uint64_t>(seed);
  SimulatedCalibration c;
  c.sim = sim::simulate(so);
  io::RecordingMeta meta = c.sim.meta;
  std::erase_if(meta.phases, drop);
  c.labelled = make_recording(c.sim.meta, c.sim.samples, "labelled");
  c.unlabelled = make_recording(meta, c.sim.samples, "unlabelled");
  return c;
}

}  // namespace handkin::calib::testing
