// The fields of each per-episode record of `corvus eval`, listed once for the exchange of
// episodes between MPI ranks (policy/parallel/byte_archive.hpp). A field left off a list is a
// field the ranks would lose: the MPI tests compare the whole evaluation JSON of 1, 2 and 3 ranks,
// and the sizes below stop the build when a record gains a field.
#pragma once

#include "policy/eval/earth_imaging_eval.hpp"
#include "policy/eval/low_thrust_eval.hpp"
#include "policy/eval/small_body_eval.hpp"

namespace corvus::policy {

template <class A, class M>
void visit_fields(
    A& a, M& m) requires std::is_same_v<std::remove_const_t<M>, EarthImagingEpisodeMetrics> {
  a(m.seed), a(m.episode_return), a(m.steps), a(m.failed), a(m.failure), a(m.overrides_by_rule);
  a(m.imaging_opportunities), a(m.images_a), a(m.images_b), a(m.imaging_steps);
  a(m.fsm_match_fraction), a(m.mean_attitude_error_imaging), a(m.min_charge_fraction);
  a(m.max_wheel_speed_fraction), a(m.max_body_rate_rad_s), a(m.mode_switches);
  a(m.mode_switch_failures), a(m.passes), a(m.access_minutes_per_pass), a(m.images_a_per_pass);
  a(m.images_b_per_pass), a(m.trajectory_hash);
}

template <class A, class M>
void visit_fields(A& a,
                  M& m) requires std::is_same_v<std::remove_const_t<M>, SmallBodyWindowMetrics> {
  a(m.window), a(m.start_s), a(m.end_s), a(m.stations), a(m.reached), a(m.completed);
  a(m.before_s), a(m.stored_bits_before), a(m.after_s), a(m.stored_bits_after);
  a(m.downlinked_bits), a(m.decisions), a(m.downlink_decisions), a(m.probability_sum);
}

template <class A, class M>
void visit_fields(A& a,
                  M& m) requires std::is_same_v<std::remove_const_t<M>, SmallBodyCovarianceBin> {
  a(m.steps), a(m.requested), a(m.probability_sum);
}

template <class A, class M>
void visit_fields(A& a,
                  M& m) requires std::is_same_v<std::remove_const_t<M>, SmallBodyEpisodeMetrics> {
  a(m.seed), a(m.episode_return), a(m.steps), a(m.days), a(m.failed), a(m.failure);
  a(m.overrides_by_rule), a(m.action_counts), a(m.delta_v_m_s), a(m.images_collected);
  a(m.images_downlinked), a(m.map_collected), a(m.map_downlinked), a(m.waypoint_changes);
  a(m.moves_refused), a(m.navigation_updates), a(m.mean_position_error_m);
  a(m.max_position_error_m), a(m.min_charge_fraction), a(m.max_buffer_fraction);
  a(m.trajectory_hash), a(m.downlink_windows), a(m.covariance_bins);
}

template <class A, class M>
void visit_fields(A& a,
                  M& m) requires std::is_same_v<std::remove_const_t<M>, LowThrustEpisodeMetrics> {
  a(m.seed), a(m.episode_return), a(m.steps), a(m.final_mass_kg), a(m.position_error);
  a(m.velocity_error), a(m.success), a(m.impulse_violation), a(m.shield_overrides);
  a(m.missed_thrust_steps), a(m.missed_thrust_start), a(m.impulse_m_s), a(m.delta_v_m_s);
  a(m.position_au), a(m.trajectory_hash);
}

// A field added to a record changes its size: these fail the build until the field is added to the
// list above too (x86-64 with GCC's layout, the platform corvus builds on).
#if defined(__x86_64__) && defined(__GLIBCXX__)
static_assert(sizeof(EarthImagingEpisodeMetrics) == 152, "list the new field in visit_fields");
static_assert(sizeof(SmallBodyWindowMetrics) == 104, "list the new field in visit_fields");
static_assert(sizeof(SmallBodyCovarianceBin) == 56, "list the new field in visit_fields");
static_assert(sizeof(SmallBodyEpisodeMetrics) == 232, "list the new field in visit_fields");
static_assert(sizeof(LowThrustEpisodeMetrics) == 160, "list the new field in visit_fields");
#endif

}  // namespace corvus::policy
