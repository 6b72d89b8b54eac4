#include "policy/env/small_body_setup.hpp"

#include <cmath>
#include <string>

#include "sim/small_body/gauss_markov.hpp"
#include "sim/small_body/mode_table.hpp"

namespace corvus::policy {
namespace {

// The `mdp` section's defaults. Every key is required in the parsed document, so `--set` can only
// change a key that is listed here.
constexpr std::string_view mdp_defaults = R"(mdp:
  # What the agent observes (eq. 16; policy/observation/small_body_observation.hpp) and, with it,
  # what the waypoint controller acts on (Sec. IV.C):
  #   truth         the true Hill state (Table 7 "Nominal"; the policies of Table 7 train on it)
  #   noisy         the Table 2 measurement, controller with the 1-sigma dead band ("SimpleNav")
  #   ekf_estimate  the EKF belief in the truth layout, controller on the belief (Table 7 "EKF")
  #   ekf           the POMDP of Sec. II.G/II.H: EKF belief, log10(diag P)/5, no map states
  #                 (Table 8, with navigation_action: true)
  observation: truth
  # Action 12, the navigation update (Sec. II.H item 6; Table 8). With it the EKF ingests a
  # measurement only after a navigation step; without it at every decision boundary.
  navigation_action: false
  reward:                     # eq. 18; Sec. IV.C evaluates A = B = C = D = 0.25, F = 1
    image: 0.25               # A, per newly imaged target: A / |T|
    map: 0.25                 # B, per newly mapped point: B / (3 |M|)
    image_downlink: 0.25      # C, per newly downlinked image: C / |T|
    map_downlink: 0.25        # D, per newly downlinked map point: D / (3 |M|)
    failure: 1.0              # F: the reward of a failure step is -F and the episode ends
  ekf:                        # Algorithm 1 (nodes/nav/ekf.hpp); R: Table 2 white noise + walk
    process_noise_psd_m2_s3: 1.0e-11  # sigma_u^2 of eq. 10, "experimentally tuned" (Sec. II.E)
    max_step_s: 10.0          # unstated: the RK4 step of the EKF's propagation (nodes/nav/ekf.hpp)
)";

constexpr std::string_view mdp_source = "small_body mdp (built in)";

bool is_mdp_key(const std::string& assignment) {
  return assignment.rfind("mdp.", 0) == 0 || assignment.rfind("mdp=", 0) == 0;
}

SmallBodyObservationVariant variant_by_name(const std::string& name) {
  for (const auto v : {SmallBodyObservationVariant::truth, SmallBodyObservationVariant::noisy,
                       SmallBodyObservationVariant::ekf_estimate, SmallBodyObservationVariant::ekf})
    if (small_body_observation_variant_name(v) == name) return v;
  return SmallBodyObservationVariant::truth;  // unreachable after Section::choice
}

}  // namespace

config::Document small_body_mdp_default_document() {
  return config::Document::parse(mdp_defaults, std::string(mdp_source));
}

SmallBodyMdpConfig parse_small_body_mdp(const config::Document& doc) {
  const config::Section root(doc, doc.root(), "");
  const config::Section mdp = root.section("mdp");
  SmallBodyMdpConfig c;
  c.observation =
      variant_by_name(mdp.choice("observation", {"truth", "noisy", "ekf_estimate", "ekf"}));
  c.navigation_action = mdp.boolean("navigation_action");
  const config::Section reward = mdp.section("reward");
  c.reward.image = reward.number("image", 0.0, 1e6);
  c.reward.map = reward.number("map", 0.0, 1e6);
  c.reward.image_downlink = reward.number("image_downlink", 0.0, 1e6);
  c.reward.map_downlink = reward.number("map_downlink", 0.0, 1e6);
  c.reward.failure = reward.number("failure", 0.0, 1e6);
  reward.finish();
  const config::Section ekf = mdp.section("ekf");
  c.ekf_process_noise_psd_m2_s3 = ekf.number("process_noise_psd_m2_s3", 0.0, 1.0);
  c.ekf_max_step_s = ekf.number("max_step_s", 1e-3, 1e4);
  ekf.finish();
  mdp.finish();
  root.finish();
  return c;
}

SmallBodySetup load_small_body_setup(const std::string& scenario_file,
                                     const std::vector<std::string>& overrides) {
  config::Document scenario_doc = scenario_file.empty()
                                      ? sim::small_body_default_document()
                                      : config::Document::load_file(scenario_file);
  config::Document mdp_doc = small_body_mdp_default_document();
  for (const std::string& o : overrides) (is_mdp_key(o) ? mdp_doc : scenario_doc).apply_set(o);
  SmallBodySetup setup{sim::parse_small_body_scenario(scenario_doc), parse_small_body_mdp(mdp_doc)};
  if (setup.mdp.observation == SmallBodyObservationVariant::truth) {
    if (setup.scenario.observation == sim::SmallBodyObservation::noisy)
      throw config::ConfigError(scenario_doc.origin_of("observation") +
                                ": observation: 'noisy' with mdp.observation 'truth': the policy "
                                "would observe the truth; set mdp.observation=noisy instead");
  } else {
    // The noisy observation and the EKF read the Table 2 measurement.
    setup.scenario.observation = sim::SmallBodyObservation::noisy;
  }
  if (small_body_observation_uses_ekf(setup.mdp.observation) &&
      !(setup.scenario.navigation.position_sigma_m > 0.0 &&
        setup.scenario.navigation.velocity_sigma_m_s > 0.0))
    throw config::ConfigError(scenario_doc.origin_of("navigation") +
                              ": navigation: the EKF needs position_sigma_m and "
                              "velocity_sigma_m_s > 0 (its R is their square)");
  return setup;
}

SmallBodyObservationScales small_body_observation_scales(const sim::SmallBodyScenario& scenario) {
  SmallBodyObservationScales scales;
  scales.radius_m = scenario.asteroid_body.radius_m;
  scales.velocity_m_s =
      std::sqrt(scenario.dynamics.asteroid_mu_m3_s2 / scenario.asteroid_body.radius_m);
  scales.target_count = sim::small_body::imaging_target_count;
  scales.delta_v_budget_m_s = scenario.control.delta_v_budget_m_s;
  return scales;
}

std::string_view small_body_navigation_mode(SmallBodyObservationVariant variant) {
  switch (small_body_flight_state(variant)) {
    case executive::SmallBodyFlightState::truth:
      return "truth";
    case executive::SmallBodyFlightState::measurement:
      return "measurement";
    case executive::SmallBodyFlightState::estimate:
      return "ekf";
  }
  return "truth";
}

executive::SmallBodyFlightState small_body_flight_state(SmallBodyObservationVariant variant) {
  switch (variant) {
    case SmallBodyObservationVariant::truth:
      return executive::SmallBodyFlightState::truth;
    case SmallBodyObservationVariant::noisy:
      return executive::SmallBodyFlightState::measurement;
    case SmallBodyObservationVariant::ekf_estimate:
    case SmallBodyObservationVariant::ekf:
      return executive::SmallBodyFlightState::estimate;
  }
  return executive::SmallBodyFlightState::truth;
}

nav::EkfParameters small_body_ekf_parameters(const SmallBodySetup& setup) {
  nav::EkfParameters p;
  p.process_noise_psd_m2_s3 = setup.mdp.ekf_process_noise_psd_m2_s3;
  p.max_step_s = setup.mdp.ekf_max_step_s;
  // R = the stationary covariance of the whole Table 2 error, white part and walk: the filter
  // does not estimate the walk, so to it the walk is measurement noise too.
  p.measurement_noise =
      sim::small_body::NavMeasurementErrorModel(setup.scenario.navigation).total_error_covariance();
  return p;
}

std::vector<std::string> small_body_action_names(bool navigation_action) {
  const int n = navigation_action ? sim::small_body::small_body_action_count
                                  : sim::small_body::small_body_action_count_without_navigation;
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a)
    names.emplace_back(
        sim::small_body::small_body_action_name(static_cast<sim::small_body::SmallBodyAction>(a)));
  return names;
}

}  // namespace corvus::policy
