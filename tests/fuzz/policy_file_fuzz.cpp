// Fuzz harness: the policy file (policy/trained/*.yaml, checkpoints) through load_policy_file,
// from a temporary file (the loader reads a path). What loads must match its own network spec
// (the loader checks sizes against it) and pass check_policy_matches against its own names.
//
// Documented refusals: config::ConfigError "<path>: <field>: <problem>", one line
// (policy_file.hpp). Nothing else is caught: std::bad_alloc from a size taken from the file, or
// a YAML::Exception from a read the loader did not guard, would be findings.
#include "policy/policy_file.hpp"
#include "sim/config/yaml_config.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const corvus::fuzz::TempDir dir;
  const std::string path = (dir.path() / "policy.yaml").string();
  corvus::fuzz::write_file(path, corvus::fuzz::as_text(data, size));
  try {
    const corvus::policy::PolicyFile p = corvus::policy::load_policy_file(path);
    const auto& spec = p.network.spec;
    if (p.observation_names.size() != static_cast<std::size_t>(spec.observation_size) ||
        p.action_names.size() != static_cast<std::size_t>(spec.action_size))
      throw corvus::fuzz::InvariantBroken("a loaded policy's names do not match its spec");
    corvus::policy::check_policy_matches(p, path, p.scenario, p.observation_names,
                                         p.action_names, spec.head);
  } catch (const corvus::config::ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "load_policy_file");
  }
  return 0;
}
