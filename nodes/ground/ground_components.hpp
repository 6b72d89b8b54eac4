// The ground's components (DESIGN.md, "Components, topology, runners"): the ground segment of each
// scenario, DDS-free. A ground component holds the contact plan it announces on /ground/schedule
// (TRANSIENT_LOCAL: a late joiner gets the latest revision) and the scripted outages it announces
// on /ground/outage before the first revision; the ground runner (nodes/graph/ground_node.hpp)
// makes the endpoints, publishes them and hands it every outage that arrives later. It is not a
// step component: it acts on no decision step, so it declares no step inputs. A ground component
// G provides:
//
//   static constexpr std::string_view participant = "ground";   // its row of the topology
//   static constexpr std::string_view scenario;
//   explicit G(const launch::ParameterSet& node_parameters);    // throws config::ConfigError
//   std::string_view starting_detail() const;  std::string running_detail() const;
//   auto latched() const;   // optional: std::tuple of input<msg::Outage>(check[, history])
//   auto outputs() const;   // std::tuple{output<msg::Schedule>(), output<msg::Outage>()}
//   void on_clock(const msg::Clock&);                  // optional: every accepted clock
//   bool on_latched(const msg::Outage&, NodeLog&);     // with latched(): a checked outage
//   const msg::Schedule& schedule() const;             // the current revision (no source)
//   std::span<const msg::Outage> scripted_outages() const;   // announced before revision 1
//   std::string revision_line() const;                 // the log line of the current revision
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "corvus/msg/fault.h"
#include "corvus/msg/ground.h"
#include "corvus/msg/sim.h"
#include "nodes/ground/ground_schedule.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/step_component.hpp"
#include "policy/env/small_body_setup.hpp"
#include "sim/low_thrust/uncertainty.hpp"

namespace corvus::ground {

/// 000: the scenario has no contact windows (revision 0, empty); the configured outages are
/// announced for the record, and nothing flies on them.
class EarthImagingGroundComponent {
 public:
  static constexpr std::string_view participant = "ground";
  static constexpr std::string_view scenario = "earth_imaging";

  explicit EarthImagingGroundComponent(const launch::ParameterSet& p);
  /// In process: the configured outages as a launch file lists them.
  explicit EarthImagingGroundComponent(std::span<const launch::Outage> outages);

  std::string_view starting_detail() const { return ""; }
  std::string running_detail() const { return std::string(scenario); }
  auto outputs() const {
    return std::tuple{graph::output<msg::Schedule>(), graph::output<msg::Outage>()};
  }

  const msg::Schedule& schedule() const { return schedule_; }
  std::span<const msg::Outage> scripted_outages() const { return outages_; }
  std::string revision_line() const;

 private:
  msg::Schedule schedule_;
  std::vector<msg::Outage> outages_;
};

/// 001 (Sec. II.G-II.I, IV.D): the DSN contact plan, every prescribed downlink window that starts
/// before the horizon plus the indicator's 24-h look-ahead, each with the stations that serve it.
/// The scripted outages are applied before the first revision; every outage that comes later (or a
/// cancellation of one) that changes the windows makes a new revision. A window an outage leaves
/// without a station stays in the plan as dropped: the policy's zero indicator, the sim's refused
/// downlink (Sec. IV.D, "simply removing the third downlink opportunity").
class SmallBodyGroundComponent {
 public:
  static constexpr std::string_view participant = "ground";
  static constexpr std::string_view scenario = "small_body";

  /// The setup of the node's `set` overrides and its `outages`. Throws config::ConfigError for an
  /// outage the plan cannot take, std::invalid_argument for more than sim::max_dsn_outages.
  explicit SmallBodyGroundComponent(const launch::ParameterSet& p);
  /// In process: the setup the environment flies and the scripted outages as a launch file lists
  /// them; throws as above, with the node's messages.
  SmallBodyGroundComponent(const policy::SmallBodySetup& setup,
                           std::span<const launch::Outage> scripted);

  std::string_view starting_detail() const { return "taking the outages announced before start"; }
  std::string running_detail() const { return "small_body DSN plan"; }
  auto latched() const {
    return std::tuple{graph::input<msg::Outage>(check_outage, graph::ReaderHistory::deep)};
  }
  auto outputs() const {
    return std::tuple{graph::output<msg::Schedule>(), graph::output<msg::Outage>()};
  }
  /// The step and sim time a new revision is stamped with.
  void on_clock(const msg::Clock& clock);

  /// nullopt for an outage the plan can take (header, a DSN station or 'all', end after start or
  /// -1 for until further notice), else the reason it is refused.
  static std::optional<std::string> check_outage(const msg::Outage& o);
  /// An outage that passed check_outage: applied (or, cancelled, revoked); logs what it did, or
  /// the reason the plan refused it (more outages in force than the sim takes). True if it made a
  /// new revision.
  bool on_latched(const msg::Outage& o, graph::NodeLog& log);
  /// Any outage: check_outage (a refused one is logged with its reason and changes nothing), then
  /// on_latched. True if it made a new revision.
  bool on_outage(const msg::Outage& o, graph::NodeLog& log);

  /// The current revision as /ground/schedule carries it (the runner stamps the source).
  const msg::Schedule& schedule() const { return schedule_; }
  /// The current revision's windows in sim seconds (dropped ones have no station).
  std::span<const sim::small_body::DownlinkWindow> windows() const { return plan_.windows(); }
  std::uint32_t revision() const { return plan_.revision(); }
  /// The launch file's outages as /ground/outage carries them (ids 1, 2, ...; no source).
  std::span<const msg::Outage> scripted_outages() const { return scripted_; }
  /// "schedule revision 2: 8 window(s), 1 dropped, 1 outage(s) in force".
  std::string revision_line() const;

 private:
  void fill_schedule();

  const double data_rate_bps_;
  const double min_elevation_rad_;
  GroundSchedule plan_;
  std::vector<msg::Outage> scripted_;
  msg::Schedule schedule_;
  std::int64_t step_ = 0;
  std::int64_t sim_time_ns_ = 0;
};

/// 002: no contact plan either (the transfer is flown without downlinks): 000's ground, named for
/// low_thrust, which also announces the launch file's scripted thruster fault on /fault/thruster
/// (a missed-thrust drill), then the marker that every scripted fault is out (the sim starts the
/// episode only after it).
class LowThrustGroundComponent : public EarthImagingGroundComponent {
 public:
  static constexpr std::string_view scenario = "low_thrust";
  /// The node's `outages` and its scripted missed thrust (`missed_thrust_start_step`,
  /// `missed_thrust_steps`).
  explicit LowThrustGroundComponent(const launch::ParameterSet& p);
  /// In process: the scripted missed-thrust event, if any.
  explicit LowThrustGroundComponent(std::optional<sim::low_thrust::MissedThrust> scripted);

  auto outputs() const {
    return std::tuple{graph::output<msg::Schedule>(), graph::output<msg::Outage>(),
                      graph::output<msg::ThrusterFault>()};
  }
  /// The scripted fault (id 1), then the end-of-scripted-faults marker (id 0).
  std::span<const msg::ThrusterFault> scripted_faults() const { return faults_; }
  std::string running_detail() const { return std::string(scenario); }
  std::string revision_line() const {
    return "schedule revision " + std::to_string(schedule().revision()) + " (" +
           std::string(scenario) + ": no contact windows), " +
           std::to_string(scripted_outages().size()) + " outage(s), " +
           std::to_string(faults_.size() - 1) + " scripted thruster fault(s)";
  }

 private:
  LowThrustGroundComponent(std::span<const launch::Outage> outages,
                           std::optional<sim::low_thrust::MissedThrust> scripted);
  std::vector<msg::ThrusterFault> faults_;
};

}  // namespace corvus::ground
