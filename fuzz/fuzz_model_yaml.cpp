// Fuzz the hand model reader and the chip calibration reader (the same YAML family): every
// input either parses or raises io::InputError, and what parses writes back to YAML that parses
// again (an InputError there escapes and is a finding).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>

#include "handkin/io/errors.h"
#include "handkin/io/model_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<handkin::HandModel> model;
  try {
    model = handkin::io::parse_model(text, "<fuzz>");
  } catch (const handkin::io::InputError&) {
  }
  if (model) handkin::io::parse_model(handkin::io::model_to_yaml(*model), "<fuzz round trip>");

  std::optional<handkin::io::ChipCalibration> chips;
  try {
    chips = handkin::io::parse_chip_calibration(text, "<fuzz>");
  } catch (const handkin::io::InputError&) {
  }
  if (chips)
    handkin::io::parse_chip_calibration(handkin::io::chip_calibration_to_yaml(*chips),
                                        "<fuzz round trip>");
  return 0;
}
