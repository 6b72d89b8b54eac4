#include "policy/observation/small_body_observation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace corvus::policy {

std::string_view small_body_observation_variant_name(SmallBodyObservationVariant variant) {
  switch (variant) {
    case SmallBodyObservationVariant::truth:
      return "truth";
    case SmallBodyObservationVariant::noisy:
      return "noisy";
    case SmallBodyObservationVariant::ekf_estimate:
      return "ekf_estimate";
    case SmallBodyObservationVariant::ekf:
      return "ekf";
  }
  return "unknown";
}

std::span<const std::string_view> small_body_observation_names(
    SmallBodyObservationVariant variant) {
  if (variant == SmallBodyObservationVariant::ekf) return small_body_observation_names_pomdp;
  return small_body_observation_names_full;
}

double small_body_log_variance_observation(double variance) {
  // Sec. II.G: log10(diag P)/5 lies in [−1, 1] for 1e-5 <= P <= 1e5; outside, it is clamped.
  if (!(variance > 0.0)) return std::isnan(variance) ? variance : -1.0;
  return std::clamp(std::log10(variance) / 5.0, -1.0, 1.0);
}

void build_small_body_observation(const SmallBodyObservationInputs& in,
                                  const SmallBodyObservationScales& scales,
                                  SmallBodyObservationVariant variant, std::span<double> out) {
  if (out.size() != small_body_observation_size(variant))
    throw std::invalid_argument("small_body observation: " + std::to_string(out.size()) +
                                " values given, the variant has " +
                                std::to_string(small_body_observation_size(variant)));
  std::size_t i = 0;
  const auto put3 = [&out, &i](const Eigen::Vector3d& v, double scale) {
    for (int k = 0; k < 3; ++k) out[i++] = v[k] / scale;
  };
  // Eq. 16, geometry: positions / R_ast, velocity / √(μ/R_ast).
  put3(in.state.head<3>(), scales.radius_m);
  put3(in.state.tail<3>(), scales.velocity_m_s);
  put3(in.nearest_target_hill_m, scales.radius_m);
  put3(in.waypoint_hill_m, scales.radius_m);
  put3(in.previous_waypoint_hill_m, scales.radius_m);
  // Science completion: counts / |T|, then (full layouts only) the Fig. 4 region fractions.
  out[i++] = static_cast<double>(in.targets_imaged) / scales.target_count;
  out[i++] = static_cast<double>(in.targets_downlinked) / scales.target_count;
  if (variant != SmallBodyObservationVariant::ekf)
    for (const auto& map : in.map_region_fraction)
      for (const double fraction : map) out[i++] = fraction;
  // Resources and the DSN.
  out[i++] = in.charge_fraction;
  out[i++] = in.in_eclipse ? 1.0 : 0.0;
  out[i++] = in.buffer_fraction;
  out[i++] = in.delta_v_used_m_s / scales.delta_v_budget_m_s;
  out[i++] = in.ground_station_indicator;
  // The POMDP's navigation quality (Sec. II.G).
  if (variant == SmallBodyObservationVariant::ekf)
    for (int k = 0; k < 6; ++k)
      out[i++] = small_body_log_variance_observation(in.covariance_diagonal[k]);
}

}  // namespace corvus::policy
