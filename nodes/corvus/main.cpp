// corvus: onboard-autonomy stack command line. `corvus <verb> --help` for each verb.
#include <cstdio>
#include <exception>
#include <string>

#include "nodes/corvus/app.hpp"
#include "policy/parallel/communicator.hpp"
#include "sim/config/yaml_config.hpp"

int main(int argc, char** argv) {
  CLI::App app{"corvus: onboard autonomy for spacecraft (simulate, train, evaluate, benchmark)"};
  const corvus::cli::Verbs verbs = corvus::cli::add_verbs(app);
  // On MPI ranks (mpirun -np R corvus train/eval) every rank meets the same refusals (a command
  // agrees on them: policy/parallel/communicator.hpp); rank 0 alone prints them.
  const bool prints_refusals = corvus::parallel::launched_rank() == 0;
  if (const auto refusal = corvus::cli::unknown_verb(app, argc, argv)) {
    if (prints_refusals) std::fputs(corvus::cli::refusal_line(*refusal).c_str(), stderr);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (prints_refusals) std::fputs(corvus::cli::refusal_line(e.what()).c_str(), stderr);
    return 2;
  }
  try {
    for (const auto& [name, run] : verbs)
      if (app.got_subcommand(name)) return run();
  } catch (const corvus::config::ConfigError& e) {
    if (prints_refusals) std::fputs(corvus::cli::refusal_line(e.what()).c_str(), stderr);
    return 2;
  } catch (const std::exception& e) {
    if (prints_refusals) std::fputs(corvus::cli::refusal_line(e.what()).c_str(), stderr);
    return 1;
  }
  return 2;
}
