// The sim node's mission book: a sim component (nodes/sim/sim_components.hpp) plus the episode's
// metrics, booked as `corvus eval` books them (policy/eval), and the mission summary the sim writes
// at the end (the JSON of `corvus eval --episodes 1`; the runner adds the "graph" object). The
// sim runner (nodes/graph/sim_node.hpp) runs these; the in-process environments step the
// components themselves and `corvus eval` books their info.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "nodes/shield/shield.hpp"
#include "nodes/sim/sim_components.hpp"
#include "policy/eval/earth_imaging_eval.hpp"
#include "policy/eval/low_thrust_eval.hpp"
#include "policy/eval/small_body_eval.hpp"

namespace corvus::sim {

/// What the sim reports of the episode at its end.
struct EpisodeSummary {
  std::string json;  ///< the `corvus eval` JSON of the episode
  double episode_return = 0.0;
  std::uint64_t trajectory_hash = 0;
};

class EarthImagingSimMission : public EarthImagingSimComponent {
 public:
  explicit EarthImagingSimMission(const launch::ParameterSet& p);
  /// /policy/request, for the policy file's name (the summary names it, as `corvus eval` does).
  auto observed() const { return std::tuple{graph::input<msg::Request>(graph::check_request)}; }
  void on_observed(const msg::Request& r, graph::NodeLog& log);

  void reset(std::uint64_t seed);
  void fly(const msg::FswConfig* config);
  EpisodeSummary finish_episode();

 private:
  shield::Shield rules_;  // the rule names of the summary
  std::optional<policy::EarthImagingMetricsAccumulator> metrics_;
  std::string policy_name_ = "graph";
};

class SmallBodySimMission : public SmallBodySimComponent {
 public:
  explicit SmallBodySimMission(const launch::ParameterSet& p);
  /// The side streams booked beside the step, never waited for by the step: /nav/estimate (the
  /// flight software's state, for the position error, and its P, for the Sec. IV.F bins) and
  /// /policy/request (the probabilities, for the Fig. 12 window means). The newest of each counts.
  auto observed() const {
    const int actions = action_count();
    return std::tuple{
        graph::input<msg::Estimate>(graph::check_small_body_estimate, graph::ReaderHistory::deep),
        graph::input<msg::Request>(
            [actions](const msg::Request& m) {
              return graph::check_small_body_request(m, actions);
            },
            graph::ReaderHistory::deep)};
  }
  void on_observed(const msg::Estimate& e, graph::NodeLog& log);
  void on_observed(const msg::Request& r, graph::NodeLog& log);
  /// The step that ended at boundary k is booked on navigation's estimate of k: true while it
  /// has not come (a live navigation publishes it before the configuration of k).
  bool awaiting(std::int64_t k) const { return estimate_step_ < k; }
  /// The decision of step k is booked with the policy's probabilities of k: true while its
  /// /policy/request has not come (the policy publishes it before the configuration of k is made,
  /// but on another writer, so it can arrive after the configuration).
  bool awaiting_decision(std::int64_t k) const { return request_step_ < k; }

  void reset(std::uint64_t seed);
  void fly(const msg::FswConfig* config);
  EpisodeSummary finish_episode();

 private:
  void book_pending();

  shield::Shield rules_;
  bool covariance_bins_;
  std::optional<policy::SmallBodyMetricsAccumulator> metrics_;
  std::string policy_name_ = "graph";
  std::optional<small_body::HillState> estimate_state_;
  small_body::HillState estimate_diag_ = small_body::HillState::Zero();
  std::int64_t estimate_step_ = -1;
  std::int64_t request_step_ = -1;
  std::vector<double> probabilities_;
  SmallBodyTelemetry after_;  // the boundary a step ended on, until its estimate arrives
  policy::SmallBodyStepInfo pending_info_;
  bool pending_ = false;
};

class LowThrustSimMission : public LowThrustSimComponent {
 public:
  explicit LowThrustSimMission(const launch::ParameterSet& p);
  /// /policy/request, for the policy file's name (the summary names it, as `corvus eval` does).
  auto observed() const {
    return std::tuple{graph::input<msg::Request>(graph::check_low_thrust_request)};
  }
  void on_observed(const msg::Request& r, graph::NodeLog& log);

  void reset(std::uint64_t seed);
  void fly(const msg::FswConfig* config);
  EpisodeSummary finish_episode();

 private:
  std::optional<policy::LowThrustMetricsAccumulator> metrics_;
  std::string policy_name_ = "graph";
  bool shield_enabled_ = false;
};

/// The mission book of each scenario's sim component.
template <class SimComponent>
struct MissionFor;
template <>
struct MissionFor<EarthImagingSimComponent> {
  using type = EarthImagingSimMission;
};
template <>
struct MissionFor<SmallBodySimComponent> {
  using type = SmallBodySimMission;
};
template <>
struct MissionFor<LowThrustSimComponent> {
  using type = LowThrustSimMission;
};
template <class SimComponent>
using MissionOf = typename MissionFor<SimComponent>::type;

}  // namespace corvus::sim
