// Fuzz harness: the PPO training config (policy/configs/*.yaml) through parse_train_config_text,
// and the resolved config written back by train_config_yaml and read again: what the loader
// accepts must round-trip (train_config.hpp: "YAML that parse_train_config reads back to the
// same config").
//
// Documented refusals: config::ConfigError naming the source and the key, one line
// (train_config.hpp). Nothing else is caught.
#include "policy/env/training_env.hpp"
#include "policy/ppo/train_config.hpp"
#include "sim/config/yaml_config.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string> scenarios = corvus::policy::training_scenarios();
  std::string text(corvus::fuzz::as_text(data, size));
  try {
    const corvus::policy::TrainConfig config =
        corvus::policy::parse_train_config_text(text, "fuzz_train.yaml", scenarios);
    const std::string resolved = corvus::policy::train_config_yaml(config);
    try {
      const corvus::policy::TrainConfig again =
          corvus::policy::parse_train_config_text(resolved, "resolved.yaml", scenarios);
      if (corvus::policy::train_config_yaml(again) != resolved)
        throw corvus::fuzz::InvariantBroken("train_config_yaml does not round-trip:\n" + resolved);
    } catch (const corvus::config::ConfigError& e) {
      throw corvus::fuzz::InvariantBroken(std::string("the resolved config is refused: ") +
                                          e.what() + "\n" + resolved);
    }
  } catch (const corvus::config::ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "parse_train_config_text");
  }
  return 0;
}
