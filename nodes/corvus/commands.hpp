// The verbs of the `corvus` command. Each registers its options on the CLI11 app and returns
// the exit code when run.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

namespace corvus::cli {

using Command = std::function<int()>;

/// A number in [lo, hi] that is finite: CLI::Range lets NaN through (every comparison with it is
/// false), and a NaN deadline or rate would never come or overflow a conversion.
inline CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
        if (!std::isfinite(v) || v < lo || v > hi)
          return "value " + text + " is not a finite number in [" + CLI::detail::to_string(lo) +
                 ", " + CLI::detail::to_string(hi) + "]";
        return {};
      },
      "FLOAT in [" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]");
}

/// A value that is not empty: CLI11 reads "" into a std::optional as "not given", so
/// `--domain-id "$UNSET"` would silently fly the default.
inline CLI::Validator non_empty() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? std::string("expected a value, got an empty string") : std::string();
      },
      "");
}

Command add_eval_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_train_command(CLI::App& app);
Command add_launch_command(CLI::App& app);
Command add_topic_command(CLI::App& app);
Command add_bag_command(CLI::App& app);
Command add_bridge_command(CLI::App& app);
Command add_outage_command(CLI::App& app);
Command add_optimize_command(CLI::App& app);
Command add_fault_command(CLI::App& app);
Command add_security_command(CLI::App& app);

/// An unsigned 64-bit integer written as digits only: CLI11 wraps "-1" to 2^64 − 1 and saturates
/// "18446744073709551616", so two different seeds would fly the same episode.
inline CLI::Validator unsigned_64() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (text.empty() || ec != std::errc{} || end != text.data() + text.size())
          return "'" + text + "' is not an integer in [0, 18446744073709551615]";
        return {};
      },
      "UINT64");
}

}  // namespace corvus::cli
