// corvus: onboard-autonomy stack command line. `corvus <verb> --help` for each verb.
#include <cstdio>
#include <exception>
#include <string>

#include "nodes/corvus/commands.hpp"
#include "sim/config/yaml_config.hpp"

int main(int argc, char** argv) {
  CLI::App app{"corvus: onboard autonomy for spacecraft (simulate, train, evaluate, benchmark)"};
  app.require_subcommand(1);
  const corvus::cli::Command eval = corvus::cli::add_eval_command(app);
  const corvus::cli::Command bench = corvus::cli::add_bench_command(app);
  const corvus::cli::Command train = corvus::cli::add_train_command(app);
  const corvus::cli::Command launch = corvus::cli::add_launch_command(app);
  const corvus::cli::Command topic = corvus::cli::add_topic_command(app);
  const corvus::cli::Command bag = corvus::cli::add_bag_command(app);
  const corvus::cli::Command outage = corvus::cli::add_outage_command(app);
  const corvus::cli::Command optimize = corvus::cli::add_optimize_command(app);
  const corvus::cli::Command fault = corvus::cli::add_fault_command(app);
  std::string verbs;
  bool known = false;
  for (const CLI::App* sub : app.get_subcommands({})) {
    verbs += (verbs.empty() ? "" : ", ") + sub->get_name();
    known = known || (argc > 1 && sub->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::fprintf(stderr, "corvus: unknown verb '%s' (expected one of: %s)\n", argv[1],
                 verbs.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "corvus: %s\n", e.what());
    return 2;
  }
  try {
    if (app.got_subcommand("eval")) return eval();
    if (app.got_subcommand("bench")) return bench();
    if (app.got_subcommand("train")) return train();
    if (app.got_subcommand("launch")) return launch();
    if (app.got_subcommand("topic")) return topic();
    if (app.got_subcommand("bag")) return bag();
    if (app.got_subcommand("outage")) return outage();
    if (app.got_subcommand("optimize")) return optimize();
    if (app.got_subcommand("fault")) return fault();
  } catch (const corvus::config::ConfigError& e) {
    std::fprintf(stderr, "corvus: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "corvus: %s\n", e.what());
    return 1;
  }
  return 2;
}
