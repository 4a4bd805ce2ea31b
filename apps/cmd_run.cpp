// handkin run --model MODEL.yaml --out EST.csv [--config estimator.yaml] REC_DIR (SPEC §5-6).
#include <csignal>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "commands.h"
#include "handkin/estimator/estimator_params.h"
#include "handkin/estimator/hand_estimator.h"
#include "handkin/io/atomic_file.h"
#include "handkin/io/errors.h"
#include "handkin/io/model_yaml.h"
#include "handkin/io/recording.h"

namespace handkin::apps {

Action add_run_command(CLI::App& root) {
  struct Options {
    std::string model, out, config, rec;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = root.add_subcommand(
      "run",
      "Run the online estimator on a recording: fingertips (mm, hand frame), joint angles "
      "(deg), segment orientations q_H_segment, hand orientation q_G_H and position, one row "
      "per hand-gyroscope sample (SPEC §5).");
  cmd->add_option("--model", opt->model, "hand model YAML (handkin fit output or truth.yaml)")
      ->required();
  cmd->add_option("--out", opt->out,
                  "estimates CSV to write (atomically); '-' writes the rows to standard output")
      ->required();
  cmd->add_option("--config", opt->config,
                  "estimator tunables YAML (format handkin-estimator/1, every key required; "
                  "default: the built-in values, the same as configs/estimator.yaml)");
  cmd->add_option("REC_DIR", opt->rec,
                  "recording folder (recording.yaml + imu.csv[.gz]); '-' reads imu.csv rows "
                  "from standard input and streams one row out per instant in")
      ->required();
  return [opt] {
    if (opt->out != "-") {
      io::check_output_file(opt->out, "--out");
      // Writing over an input (the recording's own files, the model, the configuration) would
      // destroy it when the run commits.
      std::vector<std::filesystem::path> inputs = {opt->model};
      if (!opt->config.empty()) inputs.push_back(opt->config);
      if (opt->rec != "-") {
        const io::RecordingFiles files = io::find_recording(opt->rec);
        inputs.insert(inputs.end(), {files.recording_yaml, files.imu});
        if (files.reference) inputs.push_back(*files.reference);
        if (files.truth) inputs.push_back(*files.truth);
      }
      std::error_code ec;
      const std::filesystem::path out = std::filesystem::weakly_canonical(opt->out, ec);
      for (const auto& in : inputs) {
        std::error_code ec2;
        if (!ec && out == std::filesystem::weakly_canonical(in, ec2) && !ec2)
          io::throw_input_error("--out", 0,
                                "found " + opt->out + ", one of the inputs (" + in.string() +
                                    "), expected a new file for the estimates");
      }
    }
    const HandModel model = io::read_model(opt->model);
    // Writing to standard output: a reader that closes the pipe early (`| head`) must end the
    // run cleanly (exit status 0, no message), whatever SIGPIPE disposition was inherited, so
    // SIGPIPE is ignored and run_recording turns EPIPE into a clean stop.
    if (opt->out == "-") std::signal(SIGPIPE, SIG_IGN);
    EstimatorParams params;
    if (!opt->config.empty()) params = read_estimator_params(opt->config);
    try {
      run_recording(model, params, opt->rec, opt->out);
    } catch (const std::invalid_argument& e) {
      // The model passed the reader but not the estimator's checks.
      throw io::InputError(opt->model, 0, "", opt->model + ": " + e.what());
    }
    return 0;
  };
}

}  // namespace handkin::apps
