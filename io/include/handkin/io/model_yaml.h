// The hand model YAML of SPEC §4 (truth.yaml has the same schema).
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "handkin/model/hand_model.h"

namespace handkin::io {

/// Reads and validates a model. Every problem is reported (all of them, in one InputError whose
/// message lists them one per line, the first line naming the file): unknown keys with their path,
/// wrong types, a quaternion whose norm is off by more than 1e-3, a segment shorter than 3 mm, a
/// finger with a segment or joint missing, a format other than handkin-model/1.
HandModel read_model(const std::filesystem::path& file);
HandModel parse_model(const std::string& yaml_text, const std::string& name);

/// Writes a model (atomic). Quaternions are written [w, x, y, z] with w >= 0.
void write_model(const HandModel& model, const std::filesystem::path& file);
std::string model_to_yaml(const HandModel& model);

/// A bench calibration of the glove's chips (docs/formats.md "Chip calibration"): per sensor the
/// scale/misalignment matrices T (corrected = T (raw - bias), dimensionless, det > 0) of the
/// gyroscope and the accelerometer, each optional; every other member is nullopt.
using ChipCalibration = std::map<SensorId, ImuIntrinsics>;

/// Reads and validates a chip calibration (`format: handkin-chips/1`, `intrinsics` keyed by
/// sensor name, each with optional gyr_scale_misalignment and acc_scale_misalignment). Every
/// problem in one InputError (unknown keys and sensors, a matrix that is not 3 rows of 3
/// numbers, a determinant <= 0, another format).
ChipCalibration read_chip_calibration(const std::filesystem::path& file);
ChipCalibration parse_chip_calibration(const std::string& yaml_text, const std::string& name);

/// Writes a chip calibration (atomic) in the format read_chip_calibration reads.
void write_chip_calibration(const ChipCalibration& chips, const std::filesystem::path& file);
std::string chip_calibration_to_yaml(const ChipCalibration& chips);

}  // namespace handkin::io
