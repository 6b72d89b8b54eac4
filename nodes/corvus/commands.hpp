// The verbs of the `corvus` command. Each registers its options on the CLI11 app and returns
// the exit code when run.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace corvus::cli {

using Command = std::function<int()>;

Command add_eval_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_train_command(CLI::App& app);
Command add_launch_command(CLI::App& app);
Command add_topic_command(CLI::App& app);
Command add_bag_command(CLI::App& app);
Command add_outage_command(CLI::App& app);
Command add_optimize_command(CLI::App& app);
Command add_fault_command(CLI::App& app);

}  // namespace corvus::cli
