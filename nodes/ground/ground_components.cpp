#include "nodes/ground/ground_components.hpp"

#include <cstdint>
#include <limits>
#include <stdexcept>

#include "nodes/step/message_checks.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "nodes/step/step_io.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/small_body/dsn.hpp"

namespace corvus::ground {
namespace {

constexpr std::string_view kOutageTopic = "/ground/outage";

/// The launch file's outages as /ground/outage carries them, ids 1, 2, ... in list order.
std::vector<msg::Outage> announced(std::span<const launch::Outage> outages,
                                   std::string_view reason) {
  std::vector<msg::Outage> out(outages.size());
  for (std::size_t i = 0; i < outages.size(); ++i)
    graph::fill_scripted_outage(outages[i], static_cast<std::uint32_t>(i + 1), "", reason, out[i]);
  return out;
}

/// An outage message in the plan's terms (sim seconds, a station mask), or nullopt with `why`.
std::optional<OutageNotice> to_notice(const msg::Outage& o, std::string& why) {
  const auto stations = sim::small_body::dsn_stations_by_name(o.station().to_string());
  if (!stations) {
    why = "station '" + o.station().to_string() + "' is not a DSN station (or 'all')";
    return std::nullopt;
  }
  if (o.start_ns() < 0 || (o.end_ns() != -1 && o.end_ns() <= o.start_ns())) {
    why = "end_ns not after start_ns";
    return std::nullopt;
  }
  OutageNotice n;
  n.id = o.outage_id();
  n.stations = *stations;
  n.start_s = static_cast<double>(o.start_ns()) / 1e9;
  n.end_s = o.end_ns() == -1 ? std::numeric_limits<double>::infinity()
                             : static_cast<double>(o.end_ns()) / 1e9;
  n.cancelled = o.cancelled();
  return n;
}

}  // namespace

// ---- earth_imaging -----------------------------------------------------------------------------

EarthImagingGroundComponent::EarthImagingGroundComponent(const launch::ParameterSet& p)
    : EarthImagingGroundComponent(p.has("outages")
                                      ? std::span<const launch::Outage>(p.outages("outages"))
                                      : std::span<const launch::Outage>{}) {}

EarthImagingGroundComponent::EarthImagingGroundComponent(std::span<const launch::Outage> outages)
    : outages_(announced(outages, "configured outage")) {
  schedule_.header().step(0);
  schedule_.revision(0);
}

std::string EarthImagingGroundComponent::revision_line() const {
  return "schedule revision " + std::to_string(schedule_.revision()) + " (" +
         std::string(scenario) + ": no contact windows), " + std::to_string(outages_.size()) +
         " outage(s)";
}

// ---- low_thrust ---------------------------------------------------------------------------------

namespace {
std::optional<sim::low_thrust::MissedThrust> scripted_missed_thrust(const launch::ParameterSet& p) {
  if (!p.has("missed_thrust_start_step")) {
    if (p.has("missed_thrust_steps"))
      throw config::ConfigError("ground missed_thrust_steps: given without missed_thrust_start_step");
    return std::nullopt;
  }
  const auto start = p.unsigned_integer("missed_thrust_start_step");
  const auto steps = p.has("missed_thrust_steps") ? p.unsigned_integer("missed_thrust_steps") : 1;
  if (start >= 1'000'000'000)
    throw config::ConfigError("ground missed_thrust_start_step: expected a step below 1e9");
  if (steps < 1 || steps > 10'000)
    throw config::ConfigError("ground missed_thrust_steps: expected 1 to 10000 segments");
  return sim::low_thrust::MissedThrust{static_cast<int>(start), static_cast<int>(steps)};
}
}  // namespace

LowThrustGroundComponent::LowThrustGroundComponent(const launch::ParameterSet& p)
    : LowThrustGroundComponent(p.has("outages")
                                   ? std::span<const launch::Outage>(p.outages("outages"))
                                   : std::span<const launch::Outage>{},
                               scripted_missed_thrust(p)) {}

LowThrustGroundComponent::LowThrustGroundComponent(
    std::optional<sim::low_thrust::MissedThrust> scripted)
    : LowThrustGroundComponent(std::span<const launch::Outage>{}, scripted) {}

LowThrustGroundComponent::LowThrustGroundComponent(
    std::span<const launch::Outage> outages, std::optional<sim::low_thrust::MissedThrust> scripted)
    : EarthImagingGroundComponent(outages) {
  if (scripted) {
    msg::ThrusterFault f;
    f.header().source() = "ground";
    f.fault_id(1);
    f.start_step(scripted->first_step);
    f.steps(scripted->steps);
    f.cancelled(false);
    f.reason() = "scripted missed-thrust event";
    faults_.push_back(f);
  }
  msg::ThrusterFault marker;
  marker.header().source() = "ground";
  marker.fault_id(0);
  marker.start_step(-1);
  marker.steps(0);
  marker.cancelled(false);
  marker.reason() = "end of the scripted thruster faults";
  faults_.push_back(marker);
}

// ---- small_body --------------------------------------------------------------------------------

SmallBodyGroundComponent::SmallBodyGroundComponent(const launch::ParameterSet& p)
    : SmallBodyGroundComponent(graph::load_small_body_setup(p),
                               p.has("outages")
                                   ? std::span<const launch::Outage>(p.outages("outages"))
                                   : std::span<const launch::Outage>{}) {}

SmallBodyGroundComponent::SmallBodyGroundComponent(const policy::SmallBodySetup& setup,
                                                   std::span<const launch::Outage> scripted)
    : data_rate_bps_(setup.scenario.data.transmitter_rate_bps),
      min_elevation_rad_(setup.scenario.dsn_min_elevation_rad),
      plan_(sim::dsn_schedule_of(setup.scenario),
            setup.scenario.horizon_s + sim::small_body::ground_station_indicator_horizon_s),
      scripted_(announced(scripted, "scripted outage (launch file)")) {
  for (std::size_t i = 0; i < scripted.size(); ++i) {
    if (!sim::small_body::dsn_stations_by_name(scripted[i].station))
      throw config::ConfigError("corvus-ground --param: outages: station '" + scripted[i].station +
                                "' is not a DSN station (Canberra, Goldstone, Madrid or all)");
    std::string why;
    const std::optional<OutageNotice> n = to_notice(scripted_[i], why);
    if (!n) throw config::ConfigError("corvus-ground --param: outages: " + why);
    plan_.apply(*n);
  }
  fill_schedule();
}

void SmallBodyGroundComponent::on_clock(const msg::Clock& clock) {
  step_ = clock.header().step();
  sim_time_ns_ = clock.header().sim_time_ns();
}

std::optional<std::string> SmallBodyGroundComponent::check_outage(const msg::Outage& o) {
  if (auto bad = graph::check_header(o.header())) return bad;
  std::string why;
  if (!to_notice(o, why)) return why;
  return std::nullopt;
}

bool SmallBodyGroundComponent::on_latched(const msg::Outage& o, graph::NodeLog& log) {
  std::string why;
  const std::optional<OutageNotice> n = to_notice(o, why);
  if (!n) {
    log.reject(kOutageTopic, o.header().step(), why);
    return false;
  }
  try {
    if (!plan_.apply(*n)) return false;
  } catch (const std::invalid_argument& e) {
    log.reject(kOutageTopic, o.header().step(), e.what());
    return false;
  }
  log.info(std::string(n->cancelled ? "cancelled" : "applied") + " outage " +
           std::to_string(n->id) + " (" + o.station().to_string() + ")");
  fill_schedule();
  return true;
}

bool SmallBodyGroundComponent::on_outage(const msg::Outage& o, graph::NodeLog& log) {
  if (auto why = check_outage(o)) {
    log.reject(kOutageTopic, o.header().step(), *why);
    return false;
  }
  return on_latched(o, log);
}

std::string SmallBodyGroundComponent::revision_line() const {
  int dropped = 0;
  for (const auto& w : plan_.windows()) dropped += w.available() ? 0 : 1;
  return "schedule revision " + std::to_string(plan_.revision()) + ": " +
         std::to_string(plan_.windows().size()) + " window(s), " + std::to_string(dropped) +
         " dropped, " + std::to_string(plan_.outages_in_force()) + " outage(s) in force";
}

void SmallBodyGroundComponent::fill_schedule() {
  schedule_.header().step(step_);
  schedule_.header().sim_time_ns(sim_time_ns_);
  std::vector<graph::ScheduledOutage> outages;
  for (const OutageNotice& o : plan_.outages())
    outages.push_back({o.id, sim::DsnOutage{o.stations, o.start_s, o.end_s}});
  graph::fill_small_body_schedule(plan_.windows(), plan_.revision(), outages, data_rate_bps_,
                                  min_elevation_rad_, schedule_);
}

}  // namespace corvus::ground
