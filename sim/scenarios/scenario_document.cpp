#include "sim/scenarios/scenario_document.hpp"

#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "sim/time.hpp"

namespace corvus::embedded {
std::optional<std::string_view> scenario_text(std::string_view name);
}

namespace corvus::sim {

config::Document embedded_scenario_document(std::string_view name) {
  const std::string file = std::string(name) + ".yaml";
  const auto text = embedded::scenario_text(file);
  if (!text) throw config::ConfigError(file + ": not compiled into this binary");
  return config::Document::parse(*text, file);
}

config::Document load_scenario_document(std::string_view name, const std::string& file,
                                        const std::vector<std::string>& overrides) {
  config::Document doc =
      file.empty() ? embedded_scenario_document(name) : config::Document::load_file(file);
  for (const auto& o : overrides) doc.apply_set(o);
  return doc;
}

std::string scenario_header_epoch(const config::Section& root, std::string_view name) {
  if (root.string("scenario") != name)
    root.fail("scenario", "expected '" + std::string(name) + "'");
  root.integer("version", 1, 1);
  std::string epoch = root.string("epoch_utc");
  try {
    parse_utc(epoch);
  } catch (const std::invalid_argument& e) {
    root.fail("epoch_utc", e.what());
  }
  return epoch;
}

std::string quantity(double value) {
  std::ostringstream out;
  out << std::setprecision(7) << value;
  // The default format takes an exponent from 1e7 on: below 1e9 the digits are written out.
  if (std::abs(value) >= 1e7 && std::abs(value) < 1e9) {
    out.str("");
    out << std::fixed << std::setprecision(0) << value;
  }
  return out.str();
}

Eigen::Vector3d vector3(const config::Section& s, std::string_view key) {
  const std::vector<double> v = s.numbers(key, 3);
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d unit_vector3(const config::Section& s, std::string_view key) {
  const Eigen::Vector3d v = vector3(s, key);
  if (v.norm() < 1e-12) s.fail(key, "must be a non-zero direction");
  return v.normalized();
}

}  // namespace corvus::sim
