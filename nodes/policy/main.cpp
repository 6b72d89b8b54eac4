// corvus-policy: policy inference as a node. On /nav/estimate k it builds the observation with
// build_earth_imaging_observation — the builder the trainer and `corvus eval` use, with the
// scales EarthImagingEnv uses — runs the policy file through PolicyRunner and publishes
// /policy/request k with the probabilities (the shield's ranking), the value and the inference
// time.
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
#include "nodes/graph/earth_imaging_messages.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/node_runtime.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_readers.hpp"
#include "policy/env/earth_imaging_env.hpp"
#include "policy/env/earth_imaging_setup.hpp"
#include "policy/network/policy_runner.hpp"
#include "policy/observation/earth_imaging_observation.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/random.hpp"

namespace corvus {
namespace {
using std::chrono::steady_clock;
// As make_earth_imaging_network_policy's begin_episode (policy/eval/network_policy.cpp).
constexpr std::uint64_t kSampleStreamSalt = 0x706f6c696379ULL;

int run_policy(const launch::NodeArguments& args, graph::NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  // Readers beyond the graph's own to wait for (the recorder of `corvus launch --record`).
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  if (p.text("scenario") == "small_body") return graph::run_small_body_policy(args, log);
  graph::require_earth_imaging(p, "corvus-policy");
  const std::string path = p.text("policy");
  const bool deterministic = p.boolean("deterministic");
  const sim::EarthImagingScenario scenario = graph::load_scenario(p);
  const policy::EarthImagingObservationScales scales =
      policy::earth_imaging_observation_scales(scenario);
  const std::vector<std::string> observation_names(policy::earth_imaging_observation_names.begin(),
                                                   policy::earth_imaging_observation_names.end());
  const std::vector<std::string> action_names(policy::earth_imaging_action_names.begin(),
                                              policy::earth_imaging_action_names.end());
  policy::PolicyRunner runner(path, "earth_imaging", observation_names, action_names,
                              policy::ActionHead::categorical);
  const std::string policy_name = std::filesystem::path(path).filename().string();
  sim::Random rng;

  dds::install_shutdown_handlers();
  dds::Participant participant(graph::participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the shield");
  dds::Writer request_w(participant, dds::topics::policy_request);
  if (!graph::wait_for_step_readers(request_w, "earth_imaging", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  graph::Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, graph::waking<msg::Clock>(wake));
  dds::Reader estimate_r(participant, dds::topics::nav_estimate,
                         graph::waking<msg::Estimate>(wake));
  if (!graph::wait_for_upstream(log, clock_r, estimate_r)) return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING, policy_name);

  graph::StepGate gate;
  msg::Clock clock;
  msg::Estimate estimate_scratch;
  graph::Slot<msg::Estimate> estimate;
  msg::Request request;
  request.header().source() = args.name.c_str();
  request.action_kind(msg::ACTION_MODE);
  request.policy() = policy_name.c_str();
  request.probabilities().resize(graph::kEarthImagingModes);
  std::array<double, policy::earth_imaging_observation_size> observation{};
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
    if (graph::take_clocks(clock_r, clock, gate, log, on_clock)) done = true;
    if (done) break;
    graph::drain_into(estimate_r, estimate_scratch, estimate, gate, log, graph::check_estimate);
    estimate.drop_older(gate.expected());
    if (!estimate.ready) continue;

    const std::int64_t k = gate.expected();
    const msg::Estimate& e = estimate.msg;
    policy::EarthImagingObservationInputs in;
    for (int i = 0; i < 3; ++i) {
      in.sez_position_m[i] = e.target().sez_position_m()[i];
      in.sez_velocity_m_s[i] = e.target().sez_velocity_m_s()[i];
    }
    in.attitude_error_norm = e.attitude_error_norm();
    in.body_rate_norm_rad_s = e.body_rate_norm_rad_s();
    in.max_wheel_speed_fraction = e.max_wheel_speed_fraction();
    in.charge_fraction = e.charge_fraction();
    in.time_since_image_a_s = e.time_since_capture_s()[0];
    in.time_since_image_b_s = e.time_since_capture_s()[1];
    policy::build_earth_imaging_observation(in, scales, observation);

    const auto t0 = steady_clock::now();
    const policy::PolicyInference::Output out =
        runner.act(observation, deterministic, deterministic ? nullptr : &rng);
    const auto inference_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(steady_clock::now() - t0).count();

    request.header().step(k);
    request.header().sim_time_ns(e.header().sim_time_ns());
    request.estimate_step(k);
    request.mode(out.discrete);
    for (int a = 0; a < graph::kEarthImagingModes; ++a)
      request.probabilities()[a] = out.probabilities[a];
    request.value(out.value);
    request.inference_time_ns(inference_ns);
    if (!request_w.publish(request))
      log.error("publishing /policy/request step " + std::to_string(k) + " failed");
    heartbeat.set_step(k, e.header().sim_time_ns());
    gate.finished(k);
    estimate.ready = false;
  }
  return 0;
}

}  // namespace
}  // namespace corvus

int main(int argc, char** argv) {
  return corvus::graph::run_node("policy", argc, argv, corvus::run_policy);
}
