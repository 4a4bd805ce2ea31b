// handkin fit — identify a subject's hand model from calibration recordings (SPEC §4, §6).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "handkin/calib/calibration.h"
#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"
#include "handkin/io/model_yaml.h"

namespace handkin::apps {

Action add_fit_command(CLI::App& root) {
  CLI::App* cmd = root.add_subcommand(
      "fit",
      "Fit the subject's hand model (SPEC §4) from calibration recordings and write it as YAML.\n"
      "Uses recording.yaml and imu.csv[.gz] of each REC_DIR only (never truth.yaml or\n"
      "reference.csv). Give one `calibration` recording (flat pose, flexion, free motion;\n"
      "phases from recording.yaml, else detected) and optionally a `static` recording for the\n"
      "noise densities (Allan variance). Exit status: 0 success, 2 bad usage or input, 1 internal\n"
      "failure.");
  struct Opts {
    std::string out;
    std::string method = "functional";
    std::vector<std::string> dirs;
    bool no_refine = false;
    bool no_uncertainty = false;
    double hand_length_mm = 190.0;
    double hand_breadth_mm = 85.0;
    std::string chip_calibration;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--out", o->out,
                  "Model YAML to write (atomically: a temporary file, then rename); includes the "
                  "`uncertainty` (one standard deviation per parameter) and `fit` (method, inputs, "
                  "residual RMS, solver summary, a verdict per parameter) blocks")
      ->required();
  cmd->add_option("--method", o->method,
                  "functional (default): axes, centres and lengths identified from the motion by "
                  "Ceres with robust losses and anthropometric priors; paper: the paper's eq. 34 "
                  "(flat pose + flexion axis) with anthropometric lengths and centres")
      ->check(CLI::IsMember({"functional", "paper"}));
  cmd->add_option("--hand-length-mm", o->hand_length_mm,
                  "Prior hand length (wrist crease to middle fingertip), mm; the functional method "
                  "estimates it, the paper method uses it as given (default 190)")
      ->check(CLI::Range(100.0, 300.0));
  cmd->add_option("--hand-breadth-mm", o->hand_breadth_mm,
                  "Prior hand breadth across the MCP heads, mm (default 85)")
      ->check(CLI::Range(50.0, 150.0));
  cmd->add_option("--chip-calibration", o->chip_calibration,
                  "Bench calibration of the glove's chips (format handkin-chips/1, "
                  "docs/formats.md): per sensor the gyroscope's and accelerometer's "
                  "scale/misalignment matrix T (corrected = T (raw - bias)). Applied to every raw "
                  "gyroscope and accelerometer sample before the fit; the biases are written in "
                  "the raw frame and the matrices into the model's intrinsics (so `handkin run` "
                  "applies them)");
  cmd->add_flag("--no-refine", o->no_refine,
                "Functional method: stop after the identification steps (no joint refinement, "
                "no uncertainty)");
  cmd->add_flag("--no-uncertainty", o->no_uncertainty,
                "Functional method: skip the covariance (faster; no `uncertainty` block)");
  cmd->add_option("REC_DIR", o->dirs, "Recording folders (SPEC §3)")->required();
  return [o] {
    io::check_output_file(o->out, "--out");
    // CLI11's Range lets NaN through (every comparison with it is false).
    for (const auto& [name, v] :
         {std::pair<const char*, double>{"--hand-length-mm", o->hand_length_mm},
          {"--hand-breadth-mm", o->hand_breadth_mm}})
      if (!std::isfinite(v))
        io::throw_input_error(name, 0, "found " + std::to_string(v) + ", expected a number of mm");
    calib::FitOptions fo;
    fo.method = o->method == "paper" ? calib::Method::kPaper : calib::Method::kFunctional;
    fo.prior_dims.hand_length_mm = o->hand_length_mm;
    fo.prior_dims.hand_breadth_mm = o->hand_breadth_mm;
    fo.refine = !o->no_refine;
    fo.uncertainty = !o->no_uncertainty && !o->no_refine;
    if (!o->chip_calibration.empty()) fo.chips = io::read_chip_calibration(o->chip_calibration);
    std::vector<std::filesystem::path> dirs(o->dirs.begin(), o->dirs.end());
    const HandModel model = calib::fit(dirs, fo);
    const std::vector<std::string> problems = validate(model);
    if (!problems.empty()) {
      std::string msg = "the fitted model is not valid:";
      for (const std::string& p : problems) msg += "\n  " + p;
      throw std::runtime_error(msg);
    }
    io::write_model(model, o->out);
    int not_excited = 0;
    if (model.fit)
      for (const ParameterVerdict& v : model.fit->verdicts)
        if (v.verdict == Verdict::kNotExcited) ++not_excited;
    std::cerr << "handkin fit: wrote " << o->out << " (" << (model.fit ? model.fit->method : "")
              << "; " << not_excited << " parameters not excited, see the fit block)\n";
    return 0;
  };
}

}  // namespace handkin::apps
