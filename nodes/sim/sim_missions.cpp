#include "nodes/sim/sim_missions.hpp"

#include <cmath>
#include <span>

#include "policy/observation/small_body_observation.hpp"

namespace corvus::sim {

// ---- earth_imaging ------------------------------------------------------------------------------

EarthImagingSimMission::EarthImagingSimMission(const launch::ParameterSet& p)
    : EarthImagingSimComponent(p), rules_(shield::Shield::embedded("earth_imaging")) {}

void EarthImagingSimMission::on_observed(const msg::Request& r, graph::NodeLog&) {
  if (policy_name_ == "graph" && r.policy().size() > 0) policy_name_ = r.policy().to_string();
}

void EarthImagingSimMission::reset(std::uint64_t seed) {
  EarthImagingSimComponent::reset(seed);
  metrics_.emplace(seed, rules_.state_count(), scenario_config().decision_step_s,
                   world().telemetry());
}

void EarthImagingSimMission::fly(const msg::FswConfig* config) {
  EarthImagingSimComponent::fly(config);
  metrics_->add(info(), world().telemetry());
}

EpisodeSummary EarthImagingSimMission::finish_episode() {
  policy::EarthImagingEvalResult result;
  result.policy = policy_name_;
  result.site = scenario_config().site.name;
  result.shield_enabled = shield_enabled();
  for (int i = 0; i < rules_.state_count(); ++i) result.rule_names.push_back(rules_.state_name(i));
  result.episodes.push_back(metrics_->finish(world().trajectory_hash()));
  return {policy::earth_imaging_eval_json(result), result.episodes.front().episode_return,
          world().trajectory_hash()};
}

// ---- small_body ---------------------------------------------------------------------------------

SmallBodySimMission::SmallBodySimMission(const launch::ParameterSet& p)
    : SmallBodySimComponent(p),
      rules_(shield::Shield::embedded("small_body")),
      // The Sec. IV.F bins, as `corvus eval` keeps them (small_body_tracks_covariance_bins).
      covariance_bins_(setup().mdp.navigation_action &&
                       policy::small_body_observation_uses_ekf(setup().mdp.observation)),
      probabilities_(static_cast<std::size_t>(action_count()), 0.0) {}

void SmallBodySimMission::on_observed(const msg::Estimate& e, graph::NodeLog&) {
  if (e.header().step() < estimate_step_) return;
  estimate_step_ = e.header().step();
  estimate_state_ = graph::estimate_hill_state(e);
  estimate_diag_ = graph::estimate_covariance_diagonal(e);
}

void SmallBodySimMission::on_observed(const msg::Request& r, graph::NodeLog&) {
  if (r.header().step() < request_step_) return;
  request_step_ = r.header().step();
  for (std::size_t a = 0; a < probabilities_.size(); ++a) probabilities_[a] = r.probabilities()[a];
  if (r.policy().size() > 0) policy_name_ = r.policy().to_string();
}

void SmallBodySimMission::reset(std::uint64_t seed) {
  SmallBodySimComponent::reset(seed);
  metrics_.emplace(seed, rules_.state_count(), action_count(), world().telemetry());
  metrics_->track_downlink_windows(world().schedule().windows(), horizon_s());
  if (covariance_bins_) metrics_->track_covariance_bins();
  pending_ = false;
}

void SmallBodySimMission::book_pending() {
  // The position error of the step that ended at k, from the flight software's state at k.
  const std::int64_t k = step();
  pending_info_.position_error_m =
      estimate_step_ == k && estimate_state_
          ? (estimate_state_->head<3>() - after_.hill_state.head<3>()).norm()
          : std::nan("");
  metrics_->add(pending_info_, after_);
  pending_ = false;
}

void SmallBodySimMission::fly(const msg::FswConfig* config) {
  const std::int64_t k = step();
  if (pending_) book_pending();
  SmallBodySimComponent::fly(config);
  metrics_->add_decision(
      info().requested_action,
      request_step_ == k ? std::span<const double>(probabilities_) : std::span<const double>(),
      estimate_step_ == k ? estimate_diag_.norm() : std::nan(""));
  pending_info_ = info();
  after_ = world().telemetry();
  pending_ = true;
}

EpisodeSummary SmallBodySimMission::finish_episode() {
  if (pending_) book_pending();
  policy::SmallBodyEvalResult result;
  result.policy = policy_name_;
  result.observation =
      std::string(policy::small_body_observation_variant_name(setup().mdp.observation));
  result.navigation_action = setup().mdp.navigation_action;
  result.outages = outages();  // the outages of the schedule flown last, as the ground took them
  result.probabilities = true;
  result.covariance_bins = covariance_bins_;
  result.shield_enabled = shield_enabled();
  for (int i = 0; i < rules_.state_count(); ++i) result.rule_names.push_back(rules_.state_name(i));
  result.action_names = policy::small_body_action_names(setup().mdp.navigation_action);
  metrics_->update_window_stations(world().schedule().windows());
  result.episodes.push_back(metrics_->finish(world().trajectory_hash()));
  return {policy::small_body_eval_json(result), result.episodes.front().episode_return,
          world().trajectory_hash()};
}

// ---- low_thrust ---------------------------------------------------------------------------------

LowThrustSimMission::LowThrustSimMission(const launch::ParameterSet& p)
    : LowThrustSimComponent(p) {}

void LowThrustSimMission::on_observed(const msg::Request& r, graph::NodeLog&) {
  if (policy_name_ == "graph" && r.policy().size() > 0) policy_name_ = r.policy().to_string();
}

void LowThrustSimMission::reset(std::uint64_t seed) {
  LowThrustSimComponent::reset(seed);
  metrics_.emplace(seed, scenario_config());
  shield_enabled_ = false;
}

void LowThrustSimMission::fly(const msg::FswConfig* config) {
  // The shield flew the episode if its first command was classified (shield_state ≥ 0).
  if (config != nullptr && step() == 0) shield_enabled_ = config->record().shield_state() >= 0;
  LowThrustSimComponent::fly(config);
  metrics_->add(info());
}

EpisodeSummary LowThrustSimMission::finish_episode() {
  policy::LowThrustEvalResult result;
  result.policy = policy_name_;
  result.environment = std::string(low_thrust_environment_name(scenario_config().environment));
  result.shield_enabled = shield_enabled_;
  result.success_tolerance = scenario_config().success_tolerance;
  result.initial_mass_kg = scenario_config().units.mass_kg;
  result.episodes.push_back(metrics_->finish(world().trajectory_hash()));
  result.faults = faults();
  return {policy::low_thrust_eval_json(result), result.episodes.front().episode_return,
          world().trajectory_hash()};
}

}  // namespace corvus::sim
