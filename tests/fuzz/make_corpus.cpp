// Writes the generated part of the fuzz seed corpora (run once; its output is committed under
// tests/fuzz/corpus/): serialized messages of every topic (messages/), two small policy files,
// a categorical one with a checkpoint and a gaussian one (policy_file/), and bag directories
// flattened into the bag harness's input format (bag/).
//
//   corvus_fuzz_make_corpus tests/fuzz/corpus
//
// The shipped YAML seeds (scenarios, launch files, specs, configs) are copies of the tree's files.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "nodes/dds/topics.hpp"
#include "nodes/tools/bag_storage.hpp"
#include "nodes/tools/sqlite.hpp"
#include "policy/policy_file.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace fs = std::filesystem;
namespace m = corvus::msg;

namespace {

template <class PubSub>
std::string serialize(typename PubSub::type& message) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
  if (!type.serialize(&message, &payload)) throw std::runtime_error("serialize failed");
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

void header(m::Header& h, std::int64_t step) {
  h.step(step);
  h.sim_time_ns(step * 60'000'000'000LL);
  h.source("sim");
}

// Topic index (the harness's first byte) of each topic, in the table's order.
template <class Topic>
unsigned topic_index(const Topic& topic) {
  for (unsigned i = 0; i < corvus::dds::all_topics.size(); ++i)
    if (corvus::dds::all_topics[i].name == topic.info.name) return i;
  throw std::logic_error("topic not in the table");
}

void write_messages(const fs::path& dir, std::vector<std::pair<std::string, std::string>>& bag_rows) {
  fs::create_directories(dir);
  int n = 0;
  corvus::dds::for_each_topic([&](const auto& topic) {
    using Topic = std::decay_t<decltype(topic)>;
    using PubSub = typename Topic::PubSubType;
    typename Topic::Message plain;
    const std::string empty = serialize<PubSub>(plain);
    typename Topic::Message filled;
    if constexpr (requires { filled.header(); }) header(filled.header(), 7);
    const std::string full = serialize<PubSub>(filled);
    const char pick = static_cast<char>(topic_index(topic));
    const std::string base(topic.info.name.substr(1));
    std::string file = base;
    for (char& c : file)
      if (c == '/') c = '_';
    corvus::fuzz::write_file(dir / (file + "_default"), std::string(1, pick) + empty);
    corvus::fuzz::write_file(dir / (file + "_step7"), std::string(1, pick) + full);
    bag_rows.emplace_back(std::string(topic.info.name), full);
    ++n;
  });
  // Messages with sequences filled, where the checks look at their sizes.
  {
    m::Estimate e;
    header(e.header(), 3);
    e.state(std::vector<double>(6, 0.5));
    e.covariance(std::vector<double>(36, 0.0));
    corvus::fuzz::write_file(dir / "nav_estimate_state6",
                             std::string(1, static_cast<char>(topic_index(corvus::dds::topics::nav_estimate))) +
                                 serialize<m::EstimatePubSubType>(e));
  }
  {
    m::Request r;
    header(r.header(), 3);
    r.probabilities(std::vector<double>(13, 1.0 / 13));
    corvus::fuzz::write_file(dir / "policy_request_p13",
                             std::string(1, static_cast<char>(topic_index(corvus::dds::topics::policy_request))) +
                                 serialize<m::RequestPubSubType>(r));
  }
  {
    m::Schedule s;
    header(s.header(), 0);
    std::vector<m::ContactWindow> w(3);
    for (int i = 0; i < 3; ++i) {
      w[i].start_ns(i * 3'600'000'000'000LL);
      w[i].end_ns(i * 3'600'000'000'000LL + 1'800'000'000'000LL);
    }
    s.windows(w);
    std::vector<m::OutageInForce> o(2);
    o[0].outage_id(1);
    o[0].station_mask(7);
    o[0].start_ns(3'600'000'000'000LL);
    o[0].end_ns(5'400'000'000'000LL);
    o[1].outage_id(2);
    o[1].station_mask(2);
    o[1].start_ns(0);
    o[1].end_ns(-1);
    s.outages(o);
    s.outages_applied(2);
    corvus::fuzz::write_file(dir / "ground_schedule_3windows",
                             std::string(1, static_cast<char>(topic_index(corvus::dds::topics::ground_schedule))) +
                                 serialize<m::SchedulePubSubType>(s));
  }
  std::printf("messages: %d topics\n", n);
}

void write_policies(const fs::path& dir) {
  fs::create_directories(dir);
  using namespace corvus::policy;
  for (const bool gaussian : {false, true}) {
    PolicyFile p;
    p.scenario = gaussian ? "low_thrust" : "earth_imaging";
    p.observation_names = {"a", "b", "c"};
    p.action_names = gaussian ? std::vector<std::string>{"x", "y"}
                              : std::vector<std::string>{"charge", "image"};
    NetworkSpec& s = p.network.spec;
    s.observation_size = 3;
    s.action_size = 2;
    s.head = gaussian ? ActionHead::gaussian : ActionHead::categorical;
    s.hidden = {2};
    s.activation = gaussian ? Activation::relu : Activation::tanh;
    const auto ramp = [](int n, double scale) {
      Eigen::VectorXd v(n);
      for (int i = 0; i < n; ++i) v[i] = scale * (i - n / 2);
      return v;
    };
    p.network.actor = ramp(mlp_parameter_count(3, s.hidden, 2), 0.125);
    p.network.critic = ramp(mlp_parameter_count(3, s.hidden, 1), -0.25);
    if (gaussian) p.network.log_std = Eigen::VectorXd::Constant(2, -0.5);
    p.normalization.mean = Eigen::VectorXd::Constant(3, 0.5);
    p.normalization.var = Eigen::VectorXd::Constant(3, 2.0);
    p.normalization.count = 100;
    p.training_config = "scenario: " + p.scenario + "\n";
    p.steps_trained = 4096;
    p.seed = 7;
    p.evaluation_score = gaussian ? std::nan("") : 0.75;
    p.code_version = "fuzz-seed";
    if (!gaussian) {
      p.state_vectors["adam_m"] = Eigen::VectorXd::Constant(2, 1e-3);
      p.state_text["rng"] = "12345";
    }
    save_policy_file(p, (dir / (gaussian ? "gaussian.yaml" : "categorical_checkpoint.yaml")).string());
  }
  std::printf("policy_file: 2 files\n");
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bags(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& rows) {
  fs::create_directories(dir);
  const corvus::fuzz::TempDir tmp;
  const fs::path db_path = tmp.path() / "bag_0.db3";
  {
    corvus::tools::Database db(db_path.string(), corvus::tools::Database::Mode::create);
    db.exec(corvus::tools::detail::kSchema);
    auto topic = db.prepare(
        "INSERT INTO topics(id, name, type, serialization_format, offered_qos_profiles) "
        "VALUES(?, ?, ?, 'cdr', '')");
    auto message = db.prepare("INSERT INTO messages(topic_id, timestamp, data) VALUES(?, ?, ?)");
    // Three topics, two messages each (the last one's second message truncated).
    const std::pair<std::string, std::string> types[] = {
        {"/sim/clock", "corvus/msg/Clock"},
        {"/sim/resources", "corvus/msg/Resources"},
        {"/policy/request", "corvus/msg/Request"}};
    for (std::int64_t id = 1; id <= 3; ++id) {
      const auto& [name, type] = types[id - 1];
      topic.bind(1, id).bind(2, std::string_view(name)).bind(3, std::string_view(type));
      topic.run();
      topic.reset();
      std::string payload;
      for (const auto& r : rows)
        if (r.first == name) payload = r.second;
      for (int k = 0; k < 2; ++k) {
        std::string bytes = payload;
        if (id == 3 && k == 1) bytes.resize(bytes.size() / 2);
        message.bind(1, id).bind(2, std::int64_t{1'700'000'000'000'000'000} + k * 1'000'000)
            .bind_blob(3, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
        message.run();
        message.reset();
      }
    }
  }
  const std::string db = read(db_path);
  corvus::fuzz::write_file(dir / "three_topics.db3", db);
  const std::string metadata =
      "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
      "  relative_file_paths: [bag_0.db3]\n  message_count: 6\n  topics_with_message_count:\n"
      "    - topic_metadata: {name: /sim/clock}\n      message_count: 2\n";
  corvus::fuzz::write_file(dir / "with_metadata", "#metadata\n" + metadata + "\n#db\n" + db);
  std::printf("bag: 2 inputs (%zu bytes of database)\n", db.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  std::vector<std::pair<std::string, std::string>> rows;
  write_messages(out / "messages", rows);
  write_policies(out / "policy_file");
  write_bags(out / "bag", rows);
  return 0;
}
