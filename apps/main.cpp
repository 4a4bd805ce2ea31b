// `handkin`: simulate, fit, run, eval, demo. Exit status 0 on success, 2 on bad usage or bad
// input (one message on stderr naming the file, line or key, what was found and what was
// expected), 1 on an internal failure.
#include <glog/logging.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "handkin/io/errors.h"

int main(int argc, char** argv) {
  using namespace handkin;
  // Ceres logs through glog: its warnings (a rank-deficient covariance, a residual that could
  // not be evaluated and was rejected) are the solver's working notes, not messages for the
  // user, whose outcome the fit's verdicts and exit status carry. Only fatal ones are shown,
  // on stderr (never log files); HANDKIN_SOLVER_LOG=1 shows them all for debugging.
  FLAGS_logtostderr = true;
  const char* solver_log = std::getenv("HANDKIN_SOLVER_LOG");
  FLAGS_minloglevel =
      solver_log && std::string(solver_log) == "1" ? google::GLOG_INFO : google::GLOG_FATAL;
  CLI::App app{
      "handkin: hand and finger kinematics from inertial and magnetic sensors.\n"
      "Fit a subject's hand model, run the online estimator, evaluate calibration and tracking.",
      "handkin"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "handkin 0.1.0");
  std::vector<std::pair<CLI::App*, apps::Action>> commands;
  auto add = [&](apps::Action (*adder)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    apps::Action action = adder(app);
    commands.emplace_back(app.get_subcommands({})[before], std::move(action));
  };
  add(&apps::add_simulate_command);
  add(&apps::add_fit_command);
  add(&apps::add_run_command);
  add(&apps::add_eval_command);
  add(&apps::add_demo_command);
  add(&apps::add_check_command);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "handkin: " << e.what() << "\n(run 'handkin --help' for usage)\n";
    return 2;
  }

  try {
    for (auto& [sub, action] : commands)
      if (sub->parsed()) return action();
    return 2;
  } catch (const io::InputError& e) {
    std::cerr << "handkin: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "handkin: internal error: " << e.what() << "\n";
    return 1;
  }
}
