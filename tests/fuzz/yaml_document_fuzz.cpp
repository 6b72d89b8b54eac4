// Fuzz harness: config::Document::parse, the strict YAML reader every loader starts with, and
// `--set` overrides on what it parsed. The input's first line is a `--set` assignment, the rest
// the document.
//
// Documented refusals: config::ConfigError, one line (yaml_config.hpp). YAML::Exception must
// never escape (parse turns it into a ConfigError); nothing else is caught, so std::bad_alloc,
// std::logic_error or a yaml-cpp exception from a Section read would surface as a finding.
#include "sim/config/yaml_config.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using corvus::config::ConfigError;
  const std::string_view input = corvus::fuzz::as_text(data, size);
  const std::size_t eol = input.find('\n');
  const std::string_view assignment = eol == std::string_view::npos ? input : input.substr(0, eol);
  const std::string_view text = eol == std::string_view::npos ? std::string_view{} : input.substr(eol + 1);
  try {
    corvus::config::Document doc = corvus::config::Document::parse(text, "fuzz.yaml");
    // Every reader of a Section: a key's kind decides which one refuses it, never how.
    const corvus::config::Section root(doc, doc.root(), "");
    for (const std::string& key : root.keys()) {
      try {
        (void)root.number(key);
      } catch (const ConfigError& e) {
        corvus::fuzz::expect_one_line(e.what(), "Section::number");
      }
      try {
        (void)root.integer(key, -1000, 1000);
      } catch (const ConfigError& e) {
        corvus::fuzz::expect_one_line(e.what(), "Section::integer");
      }
      try {
        (void)root.boolean(key);
      } catch (const ConfigError& e) {
        corvus::fuzz::expect_one_line(e.what(), "Section::boolean");
      }
      try {
        (void)root.strings(key);
      } catch (const ConfigError& e) {
        corvus::fuzz::expect_one_line(e.what(), "Section::strings");
      }
      try {
        (void)root.numbers(key, 3);
      } catch (const ConfigError& e) {
        corvus::fuzz::expect_one_line(e.what(), "Section::numbers");
      }
      try {
        const corvus::config::Section s = root.section(key);
        (void)s.keys();
        s.finish();
      } catch (const ConfigError& e) {
        corvus::fuzz::expect_one_line(e.what(), "Section::section");
      }
      try {
        (void)root.sections(key);
      } catch (const ConfigError& e) {
        corvus::fuzz::expect_one_line(e.what(), "Section::sections");
      }
    }
    root.finish();  // every key was read
    try {
      doc.apply_set(assignment);
      (void)doc.origin_of(std::string(assignment.substr(0, assignment.find('='))));
    } catch (const ConfigError& e) {
      corvus::fuzz::expect_one_line(e.what(), "Document::apply_set");
    }
    (void)doc.dump();
  } catch (const ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "Document::parse");
  }
  return 0;
}
