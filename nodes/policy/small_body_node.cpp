// corvus-policy for small_body (seed paper 001, Sec. II.G): on /nav/estimate k, /sim/science k and
// /sim/resources k it builds the eq. 16 observation with build_small_body_observation — the
// builder SmallBodyEnv and the trainer use — with the ground-station indicator of Sec. II.G
// computed from the schedule it holds from /ground/schedule (a window an outage dropped gives the
// paper's zero indicator, Sec. IV.D), runs the policy file and publishes /policy/request k with
// the action probabilities (the shield's ranking).
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/small_body_messages.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_readers.hpp"
#include "policy/network/policy_runner.hpp"
#include "policy/observation/small_body_observation.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/random.hpp"
#include "sim/time.hpp"

namespace corvus::graph {
namespace {
// As the small_body network policy's begin_episode (policy/eval/small_body_eval.cpp).
constexpr std::uint64_t kSampleStreamSalt = 0x706f6c696379ULL;
}  // namespace

int run_small_body_policy(const launch::NodeArguments& args, NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  const policy::SmallBodySetup setup = load_small_body_setup(p);
  const policy::SmallBodyObservationVariant variant = setup.mdp.observation;
  const int actions = small_body_action_count(setup);
  const std::string path = p.text("policy");
  const bool deterministic = p.boolean("deterministic");
  const policy::SmallBodyObservationScales scales =
      policy::small_body_observation_scales(setup.scenario);
  const std::span<const std::string_view> names = policy::small_body_observation_names(variant);
  const std::vector<std::string> observation_names(names.begin(), names.end());
  const std::vector<std::string> action_names =
      policy::small_body_action_names(setup.mdp.navigation_action);
  policy::PolicyRunner runner(path, "small_body", observation_names, action_names,
                              policy::ActionHead::categorical);
  const std::string policy_name = std::filesystem::path(path).filename().string();
  sim::small_body::DsnSchedule schedule(setup.scenario.dsn_schedule);
  sim::Random rng;

  dds::install_shutdown_handlers();
  dds::Participant participant(participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the shield");
  dds::Writer request_w(participant, dds::topics::policy_request);
  if (!wait_for_step_readers(request_w, "small_body", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  dds::Reader estimate_r(participant, dds::topics::nav_estimate,
                         waking<msg::Estimate>(wake, deep_history_qos()));
  dds::Reader science_r(participant, dds::topics::sim_science,
                        waking<msg::Science>(wake, deep_history_qos()));
  dds::Reader resources_r(participant, dds::topics::sim_resources,
                          waking<msg::Resources>(wake, deep_history_qos()));
  dds::Reader schedule_r(participant, dds::topics::ground_schedule,
                         waking<msg::Schedule>(wake, deep_history_qos()));
  if (!wait_for_upstream(log, clock_r, estimate_r, science_r, resources_r, schedule_r))
    return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING, policy_name);

  StepGate gate;
  msg::Clock clock;
  msg::Estimate estimate_scratch;
  msg::Science science_scratch;
  msg::Resources resources_scratch;
  msg::Schedule schedule_msg;
  Slot<msg::Estimate> estimate;
  Slot<msg::Science> science;
  Slot<msg::Resources> resources;
  msg::Request request;
  request.header().source() = args.name.c_str();
  request.action_kind(msg::ACTION_MODE);
  request.policy() = policy_name.c_str();
  request.probabilities().resize(static_cast<std::size_t>(actions));
  std::array<double, policy::small_body_observation_size_max> observation{};
  const std::span<double> obs(observation.data(), policy::small_body_observation_size(variant));
  bool have_schedule = false;
  std::uint32_t revision = 0;
  bool seeded = false;
  bool done = false;

  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    const auto on_clock = [&](const msg::Clock& c) {
      if (!seeded) {
        rng.reseed(c.episode_seed() ^ kSampleStreamSalt);
        seeded = true;
      }
    };
    if (take_clocks(clock_r, clock, gate, log, on_clock)) done = true;
    if (done) break;
    while (schedule_r.take(schedule_msg)) {
      if (auto why = check_small_body_schedule(schedule_msg)) {
        log.reject(schedule_r.topic().name, schedule_msg.header().step(), *why);
        continue;
      }
      schedule.set_windows(schedule_windows(schedule_msg));
      if (!have_schedule || schedule_msg.revision() != revision)
        log.info("schedule revision " + std::to_string(schedule_msg.revision()) + ": " +
                 std::to_string(schedule_msg.windows().size()) + " window(s), " +
                 std::to_string(schedule_msg.outages_applied()) + " outage(s) in force");
      revision = schedule_msg.revision();
      have_schedule = true;
    }
    drain_into(estimate_r, estimate_scratch, estimate, gate, log, check_small_body_estimate);
    drain_into(science_r, science_scratch, science, gate, log, check_small_body_science);
    drain_into(resources_r, resources_scratch, resources, gate, log, check_small_body_resources);
    estimate.drop_older(gate.expected());
    science.drop_older(gate.expected());
    resources.drop_older(gate.expected());
    if (!estimate.ready || !science.ready || !resources.ready || !have_schedule || !seeded)
      continue;

    const std::int64_t k = gate.expected();
    const double t_s = sim::ns_to_seconds(science.msg.header().sim_time_ns());
    const policy::SmallBodyObservationInputs in = small_body_observation_inputs(
        estimate.msg, science.msg, resources.msg, schedule.ground_station_indicator(t_s));
    policy::build_small_body_observation(in, scales, variant, obs);
    const auto t0 = std::chrono::steady_clock::now();
    const policy::PolicyInference::Output out =
        runner.act(obs, deterministic, deterministic ? nullptr : &rng);
    const auto inference_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count();
    request.header().step(k);
    request.header().sim_time_ns(science.msg.header().sim_time_ns());
    request.estimate_step(k);
    request.mode(out.discrete);
    for (int a = 0; a < actions; ++a)
      request.probabilities()[static_cast<std::size_t>(a)] = out.probabilities[a];
    request.value(out.value);
    request.inference_time_ns(inference_ns);
    if (!request_w.publish(request))
      log.error("publishing /policy/request step " + std::to_string(k) + " failed");
    heartbeat.set_step(k, science.msg.header().sim_time_ns());
    gate.finished(k);
    estimate.ready = science.ready = resources.ready = false;
  }
  return 0;
}

}  // namespace corvus::graph
