// Fuzz harness: the shield's safety spec (nodes/shield/specs/*.yaml) through load_safety_spec,
// and a Shield built from what it accepts.
//
// Documented refusals: config::ConfigError naming the source and the key, one line
// (safety_spec.hpp). Nothing else is caught.
#include "nodes/shield/safety_spec.hpp"
#include "nodes/shield/shield.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    corvus::shield::SafetySpec spec =
        corvus::shield::load_safety_spec(corvus::fuzz::as_text(data, size), "fuzz_spec.yaml");
    // A spec that loads is a shield that works (safety_spec.hpp): building one must not throw.
    const corvus::shield::Shield shield(std::move(spec));
    for (int i = 0; i < shield.state_count(); ++i) (void)shield.state_name(i);
    for (int i = 0; i < shield.action_count(); ++i) (void)shield.action_name(i);
    for (int i = 0; i < shield.telemetry_count(); ++i) (void)shield.telemetry_name(i);
  } catch (const corvus::config::ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "load_safety_spec");
  }
  return 0;
}
