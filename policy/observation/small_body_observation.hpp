// The small_body observation of seed paper 001 (Herrmann & Schaub), Sec. II.G, eq. 16, with the
// normalisation of Sec. II.G ("each state is normalized to a range of approximately [-1, 1]").
// One builder serves the trainer, `corvus eval` and the policy node, so what is trained is exactly
// what flies.
//
// The full layout (31 values, eq. 16 in its order):
//   ᴼr_sc, ᴼv_sc, ᴼr_t_nearest, ᴼr_w_ref, ᴼr_w_prev (3 each), targets imaged / |T|, targets
//   downlinked / |T|, the 3 maps x 3 regions collected fractions (Fig. 4), battery charge
//   fraction, eclipse (1 in the asteroid's shadow, else 0), buffer fill fraction, ΔV consumed /
//   ΔV budget, ground-station indicator (Sec. II.G: 1 in a window, else 1 − time to the next / 24
//   h).
// Positions are divided by the body radius R_ast ("normalized by the radius of the body"): the
// waypoints sit at 3, targets at 1. The paper does not say how the velocity is scaled; it is
// divided by the circular speed at the surface, √(μ_ast / R_ast) = 0.14 m/s: the canonical unit
// that goes with the length unit R_ast (as 000's observation uses √(μ/r_eq) with r_eq), and the
// size of the Hill-frame speeds that occur (a hold is ~0, the eq. 7 loop moves between
// neighbouring waypoints at up to ~K1/K2 · 390 m ≈ 0.2 m/s, i.e. ~1.4).
// The nearest target is the nearest not-yet-imaged one; once all ten are imaged its entry is 0.
//
// Variants (the columns of Table 7 and Table 8):
//  - truth: r, v are the true state (the nominal column; the policies of Table 7 are trained on
//  it);
//  - noisy: r, v are the Table 2 Gauss–Markov measurement (the SimpleNav column: the truth-trained
//    policy deployed on it, so the layout and names are the truth's);
//  - ekf_estimate: r, v are the EKF belief, same layout and names (the EKF column of Table 7: the
//    truth-trained policy deployed on the belief state);
//  - ekf: the POMDP of Sec. II.G/II.H used with the navigation mode (Table 8): r, v from the EKF,
//    NO map states ("the agent does not have access to the truth state directly, so the mapping
//    states are not provided in the state space", Sec. II.H), and log10(diag P)/5 appended, clamped
//    to [−1, 1] ("normalized to a range of [−1, 1] for 1e-5 <= P <= 1e5"): 28 values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "sim/small_body/hill_dynamics.hpp"
#include "sim/small_body/science_maps.hpp"

namespace corvus::policy {

enum class SmallBodyObservationVariant : std::uint8_t {
  truth = 0,
  noisy = 1,
  ekf_estimate = 2,
  ekf = 3,
};
/// "truth", "noisy", "ekf_estimate", "ekf" (the `mdp.observation` values).
std::string_view small_body_observation_variant_name(SmallBodyObservationVariant variant);

inline constexpr std::size_t small_body_observation_size_full = 31;
inline constexpr std::size_t small_body_observation_size_pomdp = 28;
inline constexpr std::size_t small_body_observation_size_max = small_body_observation_size_full;

/// Names in order (truth, noisy and ekf_estimate); the policy file freezes the list.
// clang-format off
inline constexpr std::array<std::string_view, small_body_observation_size_full>
    small_body_observation_names_full = {
        "r_sc_x", "r_sc_y", "r_sc_z",                        // ᴼr_sc / R_ast
        "v_sc_x", "v_sc_y", "v_sc_z",                        // ᴼv_sc / √(μ_ast/R_ast)
        "r_target_x", "r_target_y", "r_target_z",            // ᴼr_t_nearest / R_ast
        "r_waypoint_x", "r_waypoint_y", "r_waypoint_z",      // ᴼr_w_ref / R_ast
        "r_previous_x", "r_previous_y", "r_previous_z",      // ᴼr_w_prev / R_ast
        "targets_imaged", "targets_downlinked",              // / |T|
        "map_6pm_south", "map_6pm_middle", "map_6pm_north",  // Fig. 4 regions (by ê3 z)
        "map_2pm_south", "map_2pm_middle", "map_2pm_north",
        "map_10am_south", "map_10am_middle", "map_10am_north",
        "charge_fraction", "eclipse", "buffer_fraction",
        "delta_v_used",                                      // ΔV used / ΔV budget
        "ground_station",                                    // Sec. II.G indicator
};

/// Names in order of the POMDP variant `ekf`: the full list without the map states, then the
/// log-covariances.
inline constexpr std::array<std::string_view, small_body_observation_size_pomdp>
    small_body_observation_names_pomdp = {
        "r_sc_x", "r_sc_y", "r_sc_z",
        "v_sc_x", "v_sc_y", "v_sc_z",
        "r_target_x", "r_target_y", "r_target_z",
        "r_waypoint_x", "r_waypoint_y", "r_waypoint_z",
        "r_previous_x", "r_previous_y", "r_previous_z",
        "targets_imaged", "targets_downlinked",
        "charge_fraction", "eclipse", "buffer_fraction",
        "delta_v_used", "ground_station",
        "log_var_r_x", "log_var_r_y", "log_var_r_z",         // log10(P_ii)/5, P in m²
        "log_var_v_x", "log_var_v_y", "log_var_v_z",         // log10(P_ii)/5, P in m²/s²
};
// clang-format on

std::span<const std::string_view> small_body_observation_names(SmallBodyObservationVariant variant);
constexpr std::size_t small_body_observation_size(SmallBodyObservationVariant variant) {
  return variant == SmallBodyObservationVariant::ekf ? small_body_observation_size_pomdp
                                                     : small_body_observation_size_full;
}
/// Whether the variant's r, v come from the EKF (and the environment runs one).
constexpr bool small_body_observation_uses_ekf(SmallBodyObservationVariant variant) {
  return variant == SmallBodyObservationVariant::ekf ||
         variant == SmallBodyObservationVariant::ekf_estimate;
}

/// What the builder reads: the simulator's boundary telemetry and the flight software's state.
struct SmallBodyObservationInputs {
  /// [ᴼr; ᴼv] as the agent sees them: truth, the measurement or the EKF estimate (per variant).
  sim::small_body::HillState state = sim::small_body::HillState::Zero();
  Eigen::Vector3d nearest_target_hill_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d waypoint_hill_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_waypoint_hill_m = Eigen::Vector3d::Zero();
  int targets_imaged = 0;
  int targets_downlinked = 0;
  /// [map][region]: collected points of the region / points of the region.
  std::array<std::array<double, sim::small_body::map_region_count>, sim::small_body::map_count>
      map_region_fraction{};
  double charge_fraction = 0.0;
  bool in_eclipse = false;
  double buffer_fraction = 0.0;
  double delta_v_used_m_s = 0.0;
  double ground_station_indicator = 0.0;
  /// diag P of the EKF (m², m²/s²); read by the `ekf` variant only.
  sim::small_body::HillState covariance_diagonal = sim::small_body::HillState::Ones();
};

/// The normalisers of Sec. II.G.
struct SmallBodyObservationScales {
  double radius_m = 250.0;           ///< R_ast (Table 6)
  double velocity_m_s = 1.0;         ///< √(μ_ast / R_ast)
  int target_count = 10;             ///< |T| (Sec. II.B)
  double delta_v_budget_m_s = 40.0;  ///< Table 5
};

/// log10(p) / 5 clamped to [−1, 1] (Sec. II.G); a variance <= 0 gives −1, NaN stays NaN.
double small_body_log_variance_observation(double variance);

/// Writes the variant's values into `out`, which must hold small_body_observation_size(variant)
/// values (throws std::invalid_argument otherwise). No allocation.
void build_small_body_observation(const SmallBodyObservationInputs& in,
                                  const SmallBodyObservationScales& scales,
                                  SmallBodyObservationVariant variant, std::span<double> out);

}  // namespace corvus::policy
