// handkin simulate — a synthetic recording of a SPEC §7 protocol (sim/).
#include <chrono>
#include <cstdint>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "handkin/io/errors.h"
#include "handkin/sim/simulator.h"

namespace handkin::apps {
namespace {

struct SimulateArgs {
  std::string protocol;
  std::string out;
  std::string seed = "1";
  std::string trial = "0";
  std::string fingers = "thumb,index,middle,ring,little";
  std::optional<double> duration_s;
  std::string side = "left";
  bool magnetic_disturbance = false;
  bool no_noise = false;
  bool ideal_joints = false;
};

unsigned parse_fingers(const std::string& list) {
  unsigned mask = 0;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    const auto f = parse_finger(name);
    if (!f)
      throw io::InputError("", 0, "--fingers",
                           "--fingers: found '" + name +
                               "', expected a comma-separated list of thumb, index, middle, "
                               "ring, little");
    mask |= 1u << static_cast<int>(*f);
  }
  if (mask == 0)
    throw io::InputError("", 0, "--fingers",
                         "--fingers: found '" + list + "', expected at least one finger");
  return mask;
}

/// A non-negative integer option (CLI11 would wrap "-1" around for unsigned types).
std::uint64_t parse_unsigned(const std::string& option, const std::string& text,
                             std::uint64_t max) {
  const bool digits = !text.empty() && text.size() <= 20 &&
                      text.find_first_not_of("0123456789") == std::string::npos;
  std::uint64_t v = 0;
  if (digits) {
    try {
      v = std::stoull(text);
    } catch (const std::exception&) {
      v = max;  // out of range: reported below
    }
  }
  if (!digits || v > max || (v == max && text != std::to_string(max)))
    throw io::InputError(
        "", 0, option,
        option + ": found '" + text + "', expected an integer from 0 to " + std::to_string(max));
  return v;
}

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

Action add_simulate_command(CLI::App& root) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = root.add_subcommand(
      "simulate",
      "Simulate a recording of a protocol (SPEC §7) with every error source of SPEC §9 and write "
      "the folder DIR: recording.yaml, imu.csv.gz, reference.csv.gz (ground truth) and truth.yaml "
      "(the true hand model). Deterministic from --seed.");
  std::string protocols;
  for (const std::string& p : sim::protocol_names())
    protocols += (protocols.empty() ? "" : ", ") + p;
  sub->add_option("--protocol", args->protocol, "Protocol name: " + protocols)->required();
  sub->add_option("--out", args->out, "Output folder (created; files replaced atomically)")
      ->required();
  sub->add_option("--seed", args->seed,
                  "Random seed (unsigned integer): the subject, the motion's variation and the "
                  "sensor errors (default 1)");
  sub->add_option("--trial", args->trial,
                  "Repetition number (unsigned integer, default 0; a handkin extra): the same "
                  "subject and glove (--seed) performing the protocol again with new motion "
                  "variation, noise and turn-on biases");
  sub->add_option("--fingers", args->fingers,
                  "Comma-separated fingers to instrument, e.g. thumb,index (default: all five); "
                  "the hand IMU is always present");
  sub->add_option("--duration-s", args->duration_s,
                  "Length in seconds (> 0). Default: the protocol's natural length (static: 300 s, "
                  "free: 60 s). Cyclic protocols fit their number of cycles to it; longer "
                  "recordings end at rest");
  sub->add_option("--side", args->side, "Which hand: left or right (default left)");
  sub->add_flag("--magnetic-disturbance", args->magnetic_disturbance,
                "A ferromagnetic object near the hand during the middle third of the recording "
                "(phase 'magnetic_disturbance')");
  sub->add_flag("--no-noise", args->no_noise,
                "Ideal sensors: no noise, bias, scale/misalignment, quantisation, timestamp "
                "jitter, hard/soft iron or soft-tissue motion (mounting rotation and offset stay; "
                "clipping at the range stays)");
  sub->add_flag("--ideal-joints", args->ideal_joints,
                "Joints exactly the model's (ball joints at the centres, no coupled pronation), "
                "so that truth.yaml describes the hand exactly (not in SPEC §6; a handkin extra)");
  return [args] {
    sim::SimOptions o;
    o.protocol = args->protocol;
    o.seed = parse_unsigned("--seed", args->seed, UINT64_MAX);
    o.trial = static_cast<std::uint32_t>(parse_unsigned("--trial", args->trial, UINT32_MAX));
    o.fingers = parse_fingers(args->fingers);
    if (args->duration_s && !(*args->duration_s > 0.0 && *args->duration_s <= sim::kMaxDurationS))
      throw io::InputError("", 0, "--duration-s",
                           "--duration-s: found " + number(*args->duration_s) +
                               ", expected a positive number of seconds, at most " +
                               number(sim::kMaxDurationS) + " (24 h)");
    o.duration_s = args->duration_s;
    const auto side = parse_side(args->side);
    if (!side)
      throw io::InputError("", 0, "--side",
                           "--side: found '" + args->side + "', expected left or right");
    o.side = *side;
    o.magnetic_disturbance = args->magnetic_disturbance;
    o.sensor_errors = !args->no_noise;
    o.ideal_joints = args->ideal_joints;
    const auto t0 = std::chrono::steady_clock::now();
    const sim::SimSummary sum = sim::simulate_to_folder(o, args->out);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "handkin simulate: wrote " << args->out << ": protocol " << o.protocol << ", "
              << static_cast<double>(sum.instants - 1) / 200.0 << " s, " << sum.sensor_rows
              << " sensor rows, " << sum.phases << " phases (" << secs << " s)\n";
    return 0;
  };
}

}  // namespace handkin::apps
