// The topics of the node graph (DESIGN.md, "One decision step, as data"): one table mapping the
// name users type (/sim/clock) to the DDS topic name on the wire (rt/sim/clock, the ROS 2
// convention, so ROS 2 tools could see them), the registered type name (fastddsgen -typeros2:
// corvus::msg::dds_::Clock_) and the QoS kind (qos.hpp).
//
// Each topic is also a typed constant, e.g. topics::sim_clock, which carries its generated
// PubSubType so that Writer/Reader (typed_endpoint.hpp) cannot be built on the wrong type.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "corvus/msg/faultPubSubTypes.h"
#include "corvus/msg/fswPubSubTypes.h"
#include "corvus/msg/groundPubSubTypes.h"
#include "corvus/msg/healthPubSubTypes.h"
#include "corvus/msg/navPubSubTypes.h"
#include "corvus/msg/policyPubSubTypes.h"
#include "corvus/msg/shieldPubSubTypes.h"
#include "corvus/msg/simPubSubTypes.h"
#include "nodes/dds/qos.hpp"

namespace corvus::dds {

struct TopicInfo {
  std::string_view name;       ///< "/sim/clock": what users type and tools print
  std::string_view wire_name;  ///< "rt/sim/clock": the DDS topic name
  std::string_view type_name;  ///< "corvus::msg::dds_::Clock_": the registered type name
  QosKind qos;
};

/// A topic bound to its generated PubSubType (e.g. corvus::msg::ClockPubSubType).
template <class PubSubT>
struct Topic {
  using PubSubType = PubSubT;
  using Message = typename PubSubT::type;
  TopicInfo info;
};

namespace topics {
// clang-format off
inline constexpr Topic<msg::ClockPubSubType> sim_clock{
    {"/sim/clock", "rt/sim/clock", "corvus::msg::dds_::Clock_", QosKind::state_stream}};
inline constexpr Topic<msg::MeasurementPubSubType> sim_measurement{
    {"/sim/measurement", "rt/sim/measurement", "corvus::msg::dds_::Measurement_", QosKind::state_stream}};
inline constexpr Topic<msg::ResourcesPubSubType> sim_resources{
    {"/sim/resources", "rt/sim/resources", "corvus::msg::dds_::Resources_", QosKind::state_stream}};
inline constexpr Topic<msg::SciencePubSubType> sim_science{
    {"/sim/science", "rt/sim/science", "corvus::msg::dds_::Science_", QosKind::state_stream}};
inline constexpr Topic<msg::TruthPubSubType> sim_truth{
    {"/sim/truth", "rt/sim/truth", "corvus::msg::dds_::Truth_", QosKind::telemetry}};
inline constexpr Topic<msg::EstimatePubSubType> nav_estimate{
    {"/nav/estimate", "rt/nav/estimate", "corvus::msg::dds_::Estimate_", QosKind::state_stream}};
inline constexpr Topic<msg::RequestPubSubType> policy_request{
    {"/policy/request", "rt/policy/request", "corvus::msg::dds_::Request_", QosKind::state_stream}};
inline constexpr Topic<msg::CommandPubSubType> shield_command{
    {"/shield/command", "rt/shield/command", "corvus::msg::dds_::Command_", QosKind::command}};
inline constexpr Topic<msg::ShieldEventPubSubType> shield_event{
    {"/shield/event", "rt/shield/event", "corvus::msg::dds_::ShieldEvent_", QosKind::event}};
inline constexpr Topic<msg::FswConfigPubSubType> fsw_config{
    {"/fsw/config", "rt/fsw/config", "corvus::msg::dds_::FswConfig_", QosKind::configuration}};
inline constexpr Topic<msg::SchedulePubSubType> ground_schedule{
    {"/ground/schedule", "rt/ground/schedule", "corvus::msg::dds_::Schedule_", QosKind::configuration}};
inline constexpr Topic<msg::OutagePubSubType> ground_outage{
    {"/ground/outage", "rt/ground/outage", "corvus::msg::dds_::Outage_", QosKind::event}};
inline constexpr Topic<msg::ThrusterFaultPubSubType> fault_thruster{
    {"/fault/thruster", "rt/fault/thruster", "corvus::msg::dds_::ThrusterFault_", QosKind::event}};
inline constexpr Topic<msg::HeartbeatPubSubType> health_heartbeat{
    {"/health/heartbeat", "rt/health/heartbeat", "corvus::msg::dds_::Heartbeat_", QosKind::heartbeat}};
// clang-format on
}  // namespace topics

/// Every topic of the graph, in the order of DESIGN.md.
inline constexpr std::array<TopicInfo, 14> all_topics = {
    topics::sim_clock.info,       topics::sim_measurement.info, topics::sim_resources.info,
    topics::sim_science.info,     topics::sim_truth.info,       topics::nav_estimate.info,
    topics::policy_request.info,  topics::shield_command.info,  topics::shield_event.info,
    topics::fsw_config.info,      topics::ground_schedule.info, topics::ground_outage.info,
    topics::fault_thruster.info,  topics::health_heartbeat.info};

/// Calls f(topic) with each typed topic constant (generic tools: echo, record, tests).
template <class F>
void for_each_topic(F&& f) {
  f(topics::sim_clock);
  f(topics::sim_measurement);
  f(topics::sim_resources);
  f(topics::sim_science);
  f(topics::sim_truth);
  f(topics::nav_estimate);
  f(topics::policy_request);
  f(topics::shield_command);
  f(topics::shield_event);
  f(topics::fsw_config);
  f(topics::ground_schedule);
  f(topics::ground_outage);
  f(topics::fault_thruster);
  f(topics::health_heartbeat);
}

/// The table entry for a user name ("/sim/clock") or a wire name ("rt/sim/clock"); nullptr if the
/// name is not a corvus topic.
const TopicInfo* find_topic(std::string_view name);

/// ROS 2 name mapping: "/sim/clock" <-> "rt/sim/clock". Throws DdsError for a name that is not of
/// that form (user names start with '/', wire names with "rt/").
std::string to_wire_name(std::string_view user_name);
std::string to_user_name(std::string_view wire_name);

}  // namespace corvus::dds
