#include "nodes/policy/policy_components.hpp"

#include <chrono>
#include <filesystem>
#include <vector>

#include "nodes/step/small_body_messages.hpp"
#include "policy/env/earth_imaging_setup.hpp"
#include "policy/env/earth_imaging_step.hpp"
#include "sim/time.hpp"

namespace corvus::policy {
namespace {

std::vector<std::string> strings_of(std::span<const std::string_view> names) {
  return {names.begin(), names.end()};
}

/// Runs the network on `observation` and fills the request of step k.
void fill_request(std::int64_t k, std::int64_t sim_time_ns, std::span<const double> observation,
                  int actions, bool deterministic, PolicyRunner& runner, sim::Random& rng,
                  const std::string& policy_name, msg::Request& request) {
  const auto t0 = std::chrono::steady_clock::now();
  const PolicyInference::Output out =
      runner.act(observation, deterministic, deterministic ? nullptr : &rng);
  const auto inference_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  request.header().step(k);
  request.header().sim_time_ns(sim_time_ns);
  request.action_kind(msg::ACTION_MODE);
  request.policy() = policy_name.c_str();
  request.estimate_step(k);
  request.mode(out.discrete);
  request.probabilities().resize(static_cast<std::size_t>(actions));
  for (int a = 0; a < actions; ++a)
    request.probabilities()[static_cast<std::size_t>(a)] = out.probabilities[a];
  request.value(out.value);
  request.inference_time_ns(inference_ns);
}

}  // namespace

EarthImagingPolicyComponent::EarthImagingPolicyComponent(const launch::ParameterSet& p)
    : deterministic_(p.boolean("deterministic")),
      scales_(earth_imaging_observation_scales(graph::load_scenario(p))),
      runner_(p.text("policy"), "earth_imaging", strings_of(earth_imaging_observation_names),
              strings_of(earth_imaging_action_names), ActionHead::categorical),
      policy_name_(std::filesystem::path(p.text("policy")).filename().string()) {}

void EarthImagingPolicyComponent::on_clock(const msg::Clock& c) {
  if (seeded_) return;
  rng_.reseed(c.episode_seed() ^ kSampleStreamSalt);
  seeded_ = true;
}

graph::StepOutcome EarthImagingPolicyComponent::step(std::int64_t k, const Inputs& in, Out& out,
                                                     graph::NodeLog&) {
  const msg::Estimate& e = *in.get<msg::Estimate>();
  build_earth_imaging_observation(graph::earth_imaging_observation_inputs(e), scales_,
                                  observation_);
  auto& request = graph::outbox<msg::Request>(out);
  fill_request(k, e.header().sim_time_ns(), observation_, graph::kEarthImagingModes, deterministic_,
               runner_, rng_, policy_name_, request.msg);
  request.send = true;
  return {e.header().sim_time_ns()};
}

SmallBodyPolicyComponent::SmallBodyPolicyComponent(const launch::ParameterSet& p)
    : setup_(graph::load_small_body_setup(p)),
      actions_(graph::small_body_action_count(setup_)),
      deterministic_(p.boolean("deterministic")),
      scales_(small_body_observation_scales(setup_.scenario)),
      runner_(p.text("policy"), "small_body",
              strings_of(small_body_observation_names(setup_.mdp.observation)),
              small_body_action_names(setup_.mdp.navigation_action), ActionHead::categorical),
      policy_name_(std::filesystem::path(p.text("policy")).filename().string()),
      schedule_(sim::dsn_schedule_of(setup_.scenario)) {}

void SmallBodyPolicyComponent::on_clock(const msg::Clock& c) {
  if (seeded_) return;
  rng_.reseed(c.episode_seed() ^ kSampleStreamSalt);
  seeded_ = true;
}

void SmallBodyPolicyComponent::on_latched(const msg::Schedule& m, graph::NodeLog& log) {
  schedule_.set_windows(graph::schedule_windows(m));
  if (!have_schedule_ || m.revision() != revision_)
    log.info("schedule revision " + std::to_string(m.revision()) + ": " +
             std::to_string(m.windows().size()) + " window(s), " +
             std::to_string(m.outages_applied()) + " outage(s) in force");
  revision_ = m.revision();
  have_schedule_ = true;
}

graph::StepOutcome SmallBodyPolicyComponent::step(std::int64_t k, const Inputs& in, Out& out,
                                                  graph::NodeLog&) {
  const msg::Science& science = *in.get<msg::Science>();
  const std::int64_t t_ns = science.header().sim_time_ns();
  const SmallBodyObservationInputs obs = graph::small_body_observation_inputs(
      *in.get<msg::Estimate>(), science, *in.get<msg::Resources>(),
      schedule_.ground_station_indicator(sim::ns_to_seconds(t_ns)));
  const std::span<double> o(observation_.data(),
                            small_body_observation_size(setup_.mdp.observation));
  build_small_body_observation(obs, scales_, setup_.mdp.observation, o);
  auto& request = graph::outbox<msg::Request>(out);
  fill_request(k, t_ns, o, actions_, deterministic_, runner_, rng_, policy_name_, request.msg);
  request.send = true;
  return {t_ns};
}

LowThrustPolicyComponent::LowThrustPolicyComponent(const launch::ParameterSet& p)
    : scenario_(graph::load_low_thrust_scenario(p)),
      si_(scenario_.units),
      deterministic_(p.boolean("deterministic")),
      runner_(p.text("policy"), "low_thrust", strings_of(low_thrust_observation_names),
              strings_of(low_thrust_action_names), ActionHead::gaussian),
      policy_name_(std::filesystem::path(p.text("policy")).filename().string()) {}

void LowThrustPolicyComponent::on_clock(const msg::Clock& c) {
  if (seeded_) return;
  rng_.reseed(c.episode_seed() ^ kSampleStreamSalt);
  seeded_ = true;
}

graph::StepOutcome LowThrustPolicyComponent::step(std::int64_t k, const Inputs& in, Out& out,
                                                  graph::NodeLog&) {
  const msg::Estimate& e = *in.get<msg::Estimate>();
  build_low_thrust_observation(e.state(), k, scenario_.segment_time(), observation_);
  const auto t0 = std::chrono::steady_clock::now();
  const PolicyInference::Output a =
      runner_.act(observation_, deterministic_, deterministic_ ? nullptr : &rng_);
  const auto inference_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
          .count();
  const Eigen::Vector3d impulse = graph::requested_impulse_m_s(
      Eigen::Vector3d(a.continuous[0], a.continuous[1], a.continuous[2]), observation_[6],
      scenario_, si_);
  msg::Request& request = graph::outbox<msg::Request>(out).msg;
  request.header().step(k);
  request.header().sim_time_ns(e.header().sim_time_ns());
  request.action_kind(msg::ACTION_DELTA_V);
  request.policy() = policy_name_.c_str();
  request.estimate_step(k);
  request.delta_v_m_s(graph::to_array(impulse));
  request.probabilities().clear();
  request.value(a.value);
  request.inference_time_ns(inference_ns);
  graph::outbox<msg::Request>(out).send = true;
  return {e.header().sim_time_ns()};
}

}  // namespace corvus::policy
