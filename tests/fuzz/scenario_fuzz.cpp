// Fuzz harness: the scenario files (sim/scenarios/*.yaml) through each scenario's parser,
// parse_earth_imaging_scenario, parse_small_body_scenario and parse_low_thrust_scenario, after
// config::Document::parse. The input is the file; every parser reads every input (the others
// refuse it at `scenario:`, cheaply).
//
// Documented refusals: config::ConfigError naming the file and the key, one line
// (*_scenario.hpp). Nothing else is caught.
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"
#include "sim/scenarios/small_body_scenario.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using corvus::config::ConfigError;
  std::optional<corvus::config::Document> doc;
  try {
    doc.emplace(corvus::config::Document::parse(corvus::fuzz::as_text(data, size), "fuzz.yaml"));
  } catch (const ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "Document::parse");
    return 0;
  }
  try {
    (void)corvus::sim::parse_earth_imaging_scenario(*doc);
  } catch (const ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "parse_earth_imaging_scenario");
  }
  try {
    (void)corvus::sim::parse_small_body_scenario(*doc);
  } catch (const ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "parse_small_body_scenario");
  }
  try {
    (void)corvus::sim::parse_low_thrust_scenario(*doc);
  } catch (const ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "parse_low_thrust_scenario");
  }
  return 0;
}
