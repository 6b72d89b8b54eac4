// Field reflection of the corvus message set: one reflect() per IDL struct, listing its fields in
// IDL order, for the generic tools (topic echo's YAML, --field, --csv).
//
// Why a hand-written table and not Fast DDS DynamicTypes: fastddsgen 2.3's -typeobject output
// makes every generated constructor (Header, Clock, ...) call registerXTypes(), a locked
// TypeObjectFactory update with string allocations, on every message construction in every node,
// and the 2.9 DynamicData path would be a second CDR decoder beside the generated one. Here the
// generated code stays the only decoder, and a table cannot drift silently from the IDL:
//   - each entry is CORVUS_FIELD(name): the printed name is the accessor's name, and the accessor
//     must exist with a printable type, or this header does not compile;
//   - a missing or misplaced field is caught by tests/integration/topic_tools_test.cpp, which
//     serializes every topic's message through this table and requires the bytes to equal the
//     generated serializer's, field for field.
//
// reflect(m, v) calls v(name, field) for each field, where field is a reference to the member
// (const when m is const). Fields are primitives, eprosima::fastrtps::fixed_string, std::array,
// std::vector, or another reflected struct.
#pragma once

#include <array>
#include <concepts>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "corvus/msg/common.h"
#include "corvus/msg/fault.h"
#include "corvus/msg/fsw.h"
#include "corvus/msg/ground.h"
#include "corvus/msg/health.h"
#include "corvus/msg/nav.h"
#include "corvus/msg/policy.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"

namespace corvus::tools {

/// M is T or const T.
template <class M, class T>
concept MessageOf = std::same_as<std::remove_const_t<M>, T>;

// Local to this header; #undef at the end.
#define CORVUS_FIELD(name) v(#name, m.name())

// ---- common.idl ---------------------------------------------------------------------------------

template <MessageOf<msg::Header> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(step);
  CORVUS_FIELD(sim_time_ns);
  CORVUS_FIELD(source);
}

// ---- sim.idl ------------------------------------------------------------------------------------

template <MessageOf<msg::Clock> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(scenario);
  CORVUS_FIELD(episode_seed);
  CORVUS_FIELD(epoch_julian_date);
  CORVUS_FIELD(step_duration_ns);
  CORVUS_FIELD(last_step);
  CORVUS_FIELD(time_mode);
  CORVUS_FIELD(pace_rate);
  CORVUS_FIELD(episode_done);
}

template <MessageOf<msg::LandmarkObservation> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(landmark_id);
  CORVUS_FIELD(line_of_sight_b);
}

template <MessageOf<msg::Measurement> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(valid);
  CORVUS_FIELD(position_m);
  CORVUS_FIELD(velocity_m_s);
  CORVUS_FIELD(sigma_bn);
  CORVUS_FIELD(omega_bn_b_rad_s);
  CORVUS_FIELD(wheel_speed_rad_s);
  CORVUS_FIELD(landmarks);
  CORVUS_FIELD(position_sigma_m);
  CORVUS_FIELD(velocity_sigma_m_s);
  CORVUS_FIELD(attitude_sigma);
  CORVUS_FIELD(body_rate_sigma_rad_s);
  CORVUS_FIELD(line_of_sight_sigma_rad);
  CORVUS_FIELD(frame);
  CORVUS_FIELD(navigation_mode);
  CORVUS_FIELD(propagated_position_m);
  CORVUS_FIELD(propagated_velocity_m_s);
  CORVUS_FIELD(propagated_transition);
}

template <MessageOf<msg::Resources> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(charge_wh);
  CORVUS_FIELD(charge_fraction);
  CORVUS_FIELD(eclipse_factor);
  CORVUS_FIELD(energy_generated_wh);
  CORVUS_FIELD(energy_consumed_wh);
  CORVUS_FIELD(min_charge_fraction_step);
  CORVUS_FIELD(wheel_momentum_b_nms);
  CORVUS_FIELD(max_wheel_speed_fraction);
  CORVUS_FIELD(wheel_speed_norm_fraction);
  CORVUS_FIELD(max_wheel_speed_fraction_step);
  CORVUS_FIELD(dump_impulse_n_m_s);
  CORVUS_FIELD(stored_data_bits);
  CORVUS_FIELD(data_capacity_bits);
  CORVUS_FIELD(mass_kg);
  CORVUS_FIELD(propellant_kg);
  CORVUS_FIELD(wheel_overspeed);
  CORVUS_FIELD(battery_empty);
  CORVUS_FIELD(buffer_overflow);
}

template <MessageOf<msg::TargetView> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(target);
  CORVUS_FIELD(in_access);
  CORVUS_FIELD(elevation_rad);
  CORVUS_FIELD(range_m);
  CORVUS_FIELD(sez_position_m);
  CORVUS_FIELD(sez_velocity_m_s);
}

template <MessageOf<msg::Capture> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(instrument);
  CORVUS_FIELD(target);
  CORVUS_FIELD(quality);
  CORVUS_FIELD(data_bits);
  CORVUS_FIELD(preferred);
}

template <MessageOf<msg::SmallBodyScience> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(waypoint);
  CORVUS_FIELD(previous_waypoint);
  CORVUS_FIELD(waypoint_hill_m);
  CORVUS_FIELD(previous_waypoint_hill_m);
  CORVUS_FIELD(waypoint_change_time_s);
  CORVUS_FIELD(nearest_target);
  CORVUS_FIELD(nearest_target_hill_m);
  CORVUS_FIELD(targets_imaged);
  CORVUS_FIELD(targets_downlinked);
  CORVUS_FIELD(map_points_collected);
  CORVUS_FIELD(map_points_downlinked);
  CORVUS_FIELD(map_region_fraction);
  CORVUS_FIELD(in_eclipse);
  CORVUS_FIELD(buffer_fraction);
  CORVUS_FIELD(delta_v_used_m_s);
  CORVUS_FIELD(ground_station_indicator);
  CORVUS_FIELD(new_images);
  CORVUS_FIELD(new_map_points);
  CORVUS_FIELD(new_downlinked_images);
  CORVUS_FIELD(new_downlinked_map_points);
  CORVUS_FIELD(link_time_s);
  CORVUS_FIELD(failed);
}

template <MessageOf<msg::Science> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(target);
  CORVUS_FIELD(captures);
  CORVUS_FIELD(time_since_capture_s);
  CORVUS_FIELD(preferred_mode_mask);
  CORVUS_FIELD(previous_mode);
  CORVUS_FIELD(map_coverage_fraction);
  CORVUS_FIELD(downlinked_bits);
  CORVUS_FIELD(in_downlink_window);
  CORVUS_FIELD(reward);
  CORVUS_FIELD(small_body);
}

template <MessageOf<msg::Truth> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(frame);
  CORVUS_FIELD(position_m);
  CORVUS_FIELD(velocity_m_s);
  CORVUS_FIELD(sigma_bn);
  CORVUS_FIELD(omega_bn_b_rad_s);
  CORVUS_FIELD(wheel_speed_rad_s);
  CORVUS_FIELD(attitude_error_norm);
  CORVUS_FIELD(mean_attitude_error_norm);
  CORVUS_FIELD(body_rate_norm_rad_s);
  CORVUS_FIELD(max_body_rate_rad_s_step);
  CORVUS_FIELD(mass_kg);
  CORVUS_FIELD(trajectory_hash);
}

// ---- nav.idl ------------------------------------------------------------------------------------

template <MessageOf<msg::Estimate> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(kind);
  CORVUS_FIELD(measurement_step);
  CORVUS_FIELD(position_m);
  CORVUS_FIELD(velocity_m_s);
  CORVUS_FIELD(sigma_bn);
  CORVUS_FIELD(omega_bn_b_rad_s);
  CORVUS_FIELD(attitude_error_norm);
  CORVUS_FIELD(body_rate_norm_rad_s);
  CORVUS_FIELD(max_wheel_speed_fraction);
  CORVUS_FIELD(wheel_speed_norm_fraction);
  CORVUS_FIELD(charge_fraction);
  CORVUS_FIELD(data_buffer_fraction);
  CORVUS_FIELD(mass_kg);
  CORVUS_FIELD(target);
  CORVUS_FIELD(time_since_capture_s);
  CORVUS_FIELD(state);
  CORVUS_FIELD(covariance);
}

// ---- policy.idl ---------------------------------------------------------------------------------

template <MessageOf<msg::Request> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(estimate_step);
  CORVUS_FIELD(action_kind);
  CORVUS_FIELD(mode);
  CORVUS_FIELD(delta_v_m_s);
  CORVUS_FIELD(probabilities);
  CORVUS_FIELD(value);
  CORVUS_FIELD(inference_time_ns);
  CORVUS_FIELD(policy);
}

// ---- shield.idl ---------------------------------------------------------------------------------

template <MessageOf<msg::Command> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(request_step);
  CORVUS_FIELD(action_kind);
  CORVUS_FIELD(mode);
  CORVUS_FIELD(delta_v_m_s);
  CORVUS_FIELD(requested_mode);
  CORVUS_FIELD(requested_delta_v_m_s);
  CORVUS_FIELD(overridden);
  CORVUS_FIELD(shield_state);
  CORVUS_FIELD(shield_state_name);
  CORVUS_FIELD(allowed_mask);
}

template <MessageOf<msg::ShieldEvent> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(kind);
  CORVUS_FIELD(requested_mode);
  CORVUS_FIELD(commanded_mode);
  CORVUS_FIELD(requested_delta_v_m_s);
  CORVUS_FIELD(commanded_delta_v_m_s);
  CORVUS_FIELD(shield_state);
  CORVUS_FIELD(shield_state_name);
  CORVUS_FIELD(allowed_mask);
  CORVUS_FIELD(telemetry);
  CORVUS_FIELD(reason);
}

// ---- fsw.idl ------------------------------------------------------------------------------------

template <MessageOf<msg::ExecutiveRecord> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(requested_mode);
  CORVUS_FIELD(commanded_mode);
  CORVUS_FIELD(executed_mode);
  CORVUS_FIELD(overridden);
  CORVUS_FIELD(shield_state);
  CORVUS_FIELD(mode_switch);
  CORVUS_FIELD(mode_switch_failed);
  CORVUS_FIELD(preferred_mode_mask);
  CORVUS_FIELD(in_access);
  CORVUS_FIELD(image_a);
  CORVUS_FIELD(image_b);
  CORVUS_FIELD(matched_preference);
  CORVUS_FIELD(time_since_capture_s);
  CORVUS_FIELD(waypoint_move);
  CORVUS_FIELD(waypoint_changed);
  CORVUS_FIELD(waypoint_change_time_s);
}

template <MessageOf<msg::FswConfig> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(command_step);
  CORVUS_FIELD(mode);
  CORVUS_FIELD(safe_mode);
  CORVUS_FIELD(pointing);
  CORVUS_FIELD(instrument);
  CORVUS_FIELD(transmitter_on);
  CORVUS_FIELD(momentum_dump);
  CORVUS_FIELD(nav_update);
  CORVUS_FIELD(waypoint);
  CORVUS_FIELD(waypoint_position_m);
  CORVUS_FIELD(delta_v_m_s);
  CORVUS_FIELD(duration_ns);
  CORVUS_FIELD(control_on_estimate);
  CORVUS_FIELD(control_dead_band);
  CORVUS_FIELD(estimate_position_m);
  CORVUS_FIELD(estimate_velocity_m_s);
  CORVUS_FIELD(record);
}

// ---- ground.idl ---------------------------------------------------------------------------------

template <MessageOf<msg::ContactWindow> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(station);
  CORVUS_FIELD(start_ns);
  CORVUS_FIELD(end_ns);
  CORVUS_FIELD(min_elevation_rad);
  CORVUS_FIELD(data_rate_bps);
  CORVUS_FIELD(station_mask);
}

template <MessageOf<msg::OutageInForce> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(outage_id);
  CORVUS_FIELD(station_mask);
  CORVUS_FIELD(start_ns);
  CORVUS_FIELD(end_ns);
}

template <MessageOf<msg::Schedule> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(revision);
  CORVUS_FIELD(outages_applied);
  CORVUS_FIELD(windows);
  CORVUS_FIELD(outages);
}

template <MessageOf<msg::Outage> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(outage_id);
  CORVUS_FIELD(station);
  CORVUS_FIELD(start_ns);
  CORVUS_FIELD(end_ns);
  CORVUS_FIELD(cancelled);
  CORVUS_FIELD(reason);
}

// ---- fault.idl ----------------------------------------------------------------------------------

template <MessageOf<msg::ThrusterFault> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(header);
  CORVUS_FIELD(fault_id);
  CORVUS_FIELD(start_step);
  CORVUS_FIELD(steps);
  CORVUS_FIELD(cancelled);
  CORVUS_FIELD(reason);
}

// ---- health.idl ---------------------------------------------------------------------------------

template <MessageOf<msg::Heartbeat> M, class V>
void reflect(M& m, V&& v) {
  CORVUS_FIELD(node);
  CORVUS_FIELD(header);
  CORVUS_FIELD(sequence_number);
  CORVUS_FIELD(wall_time_ns);
  CORVUS_FIELD(period_ns);
  CORVUS_FIELD(pid);
  CORVUS_FIELD(state);
  CORVUS_FIELD(detail);
}

#undef CORVUS_FIELD

// ---- traits for visitors ------------------------------------------------------------------------

namespace detail {
struct NullVisitor {
  template <class T>
  void operator()(const char*, const T&) const {}
};
template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};
template <class T>
struct IsStdVector : std::false_type {};
template <class T, class A>
struct IsStdVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsFixedString : std::false_type {};
template <std::size_t N>
struct IsFixedString<eprosima::fastrtps::fixed_string<N>> : std::true_type {};
}  // namespace detail

/// A struct of the message set (has a reflect()).
template <class T>
concept Reflected = requires(const T& t) {
  reflect(t, detail::NullVisitor{});
};

template <class T>
inline constexpr bool is_std_array_v = detail::IsStdArray<std::remove_cv_t<T>>::value;
template <class T>
inline constexpr bool is_std_vector_v = detail::IsStdVector<std::remove_cv_t<T>>::value;
template <class T>
inline constexpr bool is_fixed_string_v = detail::IsFixedString<std::remove_cv_t<T>>::value;

}  // namespace corvus::tools
