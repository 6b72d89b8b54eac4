// Fuzz harness: the bag readers of `corvus bag info` and `corvus bag export` (read_bag,
// format_bag_info, metadata_yaml, export_bag_csv of every topic the bag lists) on a bag directory
// whose database file is the input. An input that starts with "#metadata\n" carries a
// metadata.yaml first, up to a line "#db": the rest is the database. The directory is emptied
// before each input, so a -wal or -shm file a previous input left cannot leak into the next.
//
// Documented refusals: tools::ArgumentError (not a bag, a topic that is not corvus's) and
// tools::ToolError (an unreadable database, a message that does not decode), one line each
// (bag.hpp). Nothing else is caught: a tools::SqliteError the readers forgot to wrap, a
// YAML::Exception from metadata.yaml, or std::bad_alloc would be findings.
#include "nodes/tools/bag.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  namespace t = corvus::tools;
  static const corvus::fuzz::TempDir tmp;
  const fs::path bag = tmp.path() / "bag";
  fs::remove_all(bag);
  fs::create_directory(bag);
  std::string_view input = corvus::fuzz::as_text(data, size);
  constexpr std::string_view kMeta = "#metadata\n", kDb = "\n#db\n";
  if (input.substr(0, kMeta.size()) == kMeta) {
    const std::size_t end = input.find(kDb);
    const std::string_view meta = input.substr(kMeta.size(), end == std::string_view::npos
                                                                  ? std::string_view::npos
                                                                  : end - kMeta.size());
    corvus::fuzz::write_file(bag / "metadata.yaml", meta);
    input = end == std::string_view::npos ? std::string_view{} : input.substr(end + kDb.size());
  }
  corvus::fuzz::write_file(bag / "bag_0.db3", input);

  const auto refused = [](const std::exception& e, const char* where) {
    corvus::fuzz::expect_one_line(e.what(), where);
  };
  t::BagSummary summary;
  try {
    summary = t::read_bag(bag.string());
  } catch (const t::ArgumentError& e) {
    refused(e, "read_bag");
    return 0;
  } catch (const t::ToolError& e) {
    refused(e, "read_bag");
    return 0;
  }
  (void)t::format_bag_info(summary);
  (void)t::metadata_yaml(summary);
  std::size_t exported = 0;
  for (const t::BagTopic& topic : summary.topics) {
    if (++exported > 4) break;  // bounded work per input
    try {
      const t::BagCsv csv = t::export_bag_csv(bag.string(), topic.name);
      static const bool verbose = std::getenv("CORVUS_FUZZ_VERBOSE") != nullptr;
      if (verbose) std::fprintf(stderr, "export %s: %llu rows\n", topic.name.c_str(),
                                static_cast<unsigned long long>(csv.rows));
    } catch (const t::ArgumentError& e) {
      refused(e, "export_bag_csv");
    } catch (const t::ToolError& e) {
      refused(e, "export_bag_csv");
    }
  }
  return 0;
}
