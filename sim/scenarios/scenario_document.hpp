// What every scenario file shares: its text compiled into the binary (or a file given instead),
// the `--set` overrides, the header every scenario starts with, and vector-valued keys.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "sim/config/yaml_config.hpp"

namespace corvus::sim {

/// The built-in `<name>.yaml` of sim/scenarios (compiled into the binary). Throws
/// config::ConfigError if it is not there.
config::Document embedded_scenario_document(std::string_view name);

/// The embedded scenario `name`, or `file` when non-empty, with the `--set` overrides applied in
/// order. Errors name the file or the --set and the key.
config::Document load_scenario_document(std::string_view name, const std::string& file,
                                        const std::vector<std::string>& overrides);

/// Checks `scenario: <name>` and `version: 1`, and returns the `epoch_utc` after checking that it
/// parses as a UTC date.
std::string scenario_header_epoch(const config::Section& root, std::string_view name);

/// A physical value for a refusal: 7 significant digits, no exponent from 1e-4 to 1e9 ("6000",
/// "6378.137", "0.004652", "696000000").
std::string quantity(double value);

/// A 3-vector key; a direction is refused when it has no length, and returned normalised.
Eigen::Vector3d vector3(const config::Section& s, std::string_view key);
Eigen::Vector3d unit_vector3(const config::Section& s, std::string_view key);

}  // namespace corvus::sim
