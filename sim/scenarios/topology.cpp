#include "sim/scenarios/topology.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace corvus::sim {
namespace {
using enum ReadKind;

// 000 (Sec. III-V): the simulator's truth stands in for navigation (a declared pass-through), the
// shield reads the resources and the body rate, the executive the target in view.
constexpr Topology kEarthImaging{
    "earth_imaging",
    {{
        {"ground", {{{"/sim/clock", clock}}}, {"/ground/schedule", "/ground/outage"}},
        {"sim",
         {{{"/fsw/config", step}, {"/policy/request", observed}}},
         {"/sim/clock", "/sim/measurement", "/sim/resources", "/sim/science", "/sim/truth"}},
        {"nav",
         {{{"/sim/clock", clock},
           {"/sim/measurement", step},
           {"/sim/resources", step},
           {"/sim/science", step},
           {"/sim/truth", step}}},
         {"/nav/estimate"}},
        {"policy", {{{"/sim/clock", clock}, {"/nav/estimate", step}}}, {"/policy/request"}},
        {"shield",
         {{{"/sim/clock", clock},
           {"/policy/request", step},
           {"/sim/resources", step},
           {"/nav/estimate", step}}},
         {"/shield/command", "/shield/event"}},
        {"executive",
         {{{"/sim/clock", clock}, {"/sim/science", step}, {"/shield/command", step}}},
         {"/fsw/config"}},
    }}};

// 001 (Sec. II-IV): the EKF (Algorithm 1) estimates the Hill-frame state from the measurement, the
// ground announces the DSN windows with the outages in force, the sim books the estimate (the
// position error, Sec. IV.F's bins) and the policy's probabilities (Fig. 12) beside the step.
constexpr Topology kSmallBody{
    "small_body",
    {{
        {"ground",
         {{{"/sim/clock", clock}, {"/ground/outage", latched}}},
         {"/ground/schedule", "/ground/outage"}},
        {"sim",
         {{{"/fsw/config", step},
           {"/ground/schedule", latched},
           {"/nav/estimate", observed},
           {"/policy/request", observed}}},
         {"/sim/clock", "/sim/measurement", "/sim/resources", "/sim/science", "/sim/truth"}},
        {"nav",
         {{{"/sim/clock", clock}, {"/sim/measurement", step}, {"/sim/truth", step}}},
         {"/nav/estimate"}},
        {"policy",
         {{{"/sim/clock", clock},
           {"/nav/estimate", step},
           {"/sim/science", step},
           {"/sim/resources", step},
           {"/ground/schedule", latched}}},
         {"/policy/request"}},
        {"shield",
         {{{"/sim/clock", clock},
           {"/policy/request", step},
           {"/sim/resources", step},
           {"/sim/science", step},
           {"/nav/estimate", step}}},
         {"/shield/command", "/shield/event"}},
        {"executive",
         {{{"/sim/clock", clock},
           {"/sim/science", step},
           {"/sim/measurement", step},
           {"/nav/estimate", step},
           {"/shield/command", step}}},
         {"/fsw/config"}},
    }}};

// 002 (Secs. "Formulating an Earth-Mars Mission", "Uncertainties"): navigation serves the
// observation of eq. 15 (with eqs 18-19's noise), the shield limits the impulse to eq. 8's, the
// executive makes it the segment's configuration; the ground has no contact plan.
constexpr Topology kLowThrust{
    "low_thrust",
    {{
        {"ground",
         {{{"/sim/clock", clock}}},
         {"/ground/schedule", "/ground/outage", "/fault/thruster"}},
        {"sim",
         {{{"/fsw/config", step}, {"/fault/thruster", latched}, {"/policy/request", observed}}},
         {"/sim/clock", "/sim/measurement", "/sim/resources", "/sim/science", "/sim/truth"}},
        {"nav",
         {{{"/sim/clock", clock}, {"/sim/measurement", step}, {"/sim/resources", step}}},
         {"/nav/estimate"}},
        {"policy", {{{"/sim/clock", clock}, {"/nav/estimate", step}}}, {"/policy/request"}},
        {"shield",
         {{{"/sim/clock", clock}, {"/policy/request", step}, {"/sim/resources", step}}},
         {"/shield/command", "/shield/event"}},
        {"executive", {{{"/sim/clock", clock}, {"/shield/command", step}}}, {"/fsw/config"}},
    }}};

constexpr std::array<std::string_view, 3> kScenarios{"earth_imaging", "small_body", "low_thrust"};

}  // namespace

bool Participant::reads_topic(std::string_view topic) const {
  return std::any_of(reads.begin(), reads.end(),
                     [topic](const TopicRead& r) { return !r.topic.empty() && r.topic == topic; });
}

bool Participant::writes_topic(std::string_view topic) const {
  return std::any_of(writes.begin(), writes.end(),
                     [topic](std::string_view w) { return !w.empty() && w == topic; });
}

const Participant* Topology::find(std::string_view participant) const {
  for (const Participant& p : participants) {
    if (p.name == participant) return &p;
  }
  return nullptr;
}

std::vector<std::string_view> Topology::readers(std::string_view topic) const {
  std::vector<std::string_view> out;
  for (const Participant& p : participants) {
    if (p.reads_topic(topic)) out.push_back(p.name);
  }
  return out;
}

std::vector<std::string_view> Topology::writers(std::string_view topic) const {
  std::vector<std::string_view> out;
  for (const Participant& p : participants) {
    if (p.writes_topic(topic)) out.push_back(p.name);
  }
  return out;
}

std::vector<std::string_view> Topology::written_topics() const {
  std::vector<std::string_view> out;
  for (const Participant& p : participants) {
    for (const std::string_view w : p.writes) {
      if (!w.empty() && std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
    }
  }
  return out;
}

const Topology& scenario_topology(std::string_view scenario) {
  if (scenario == kEarthImaging.scenario) return kEarthImaging;
  if (scenario == kSmallBody.scenario) return kSmallBody;
  if (scenario == kLowThrust.scenario) return kLowThrust;
  throw std::invalid_argument("no node graph is declared for scenario '" + std::string(scenario) +
                              "'");
}

std::span<const std::string_view> topology_scenarios() {
  return kScenarios;
}

}  // namespace corvus::sim
