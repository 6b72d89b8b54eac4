// The uncertainty models of seed paper 002 (eqs 16-22, Table 2), each drawing from a generator the
// component that needs it owns and seeds from the episode seed: the sim's state noise, control
// errors and missed-thrust schedule, navigation's observation noise.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "sim/random.hpp"

namespace corvus::sim::low_thrust {

/// Streams of the episode seed (sim/random.hpp derive_stream_seed), one per model.
inline constexpr std::uint64_t state_noise_stream = 0x201;
inline constexpr std::uint64_t control_error_stream = 0x202;
inline constexpr std::uint64_t missed_thrust_stream = 0x203;
inline constexpr std::uint64_t observation_noise_stream = 0x204;

/// Eqs 16 and 19: δr ~ N(0, σ_r² I3), δv ~ N(0, σ_v² I3), added to `position` and `velocity`.
void add_gaussian_noise(Eigen::Vector3d& position, Eigen::Vector3d& velocity, double position_sigma,
                        double velocity_sigma, Random& rng);

/// Eqs 21-22: u = (1 + δu) A a, A the small-angle rotation of Euler angles δφ, δϑ, δψ.
Eigen::Vector3d perturbed_impulse(const Eigen::Vector3d& commanded, double delta_phi,
                                  double delta_theta, double delta_psi, double delta_u);

/// Eq. 20 drawn: δφ, δϑ, δψ ~ N(0, σ_angle²), δu ~ N(0, σ_u²), then eqs 21-22.
Eigen::Vector3d draw_perturbed_impulse(const Eigen::Vector3d& commanded, double angle_sigma_rad,
                                       double magnitude_sigma, Random& rng);

/// A missed-thrust event (MTE): no thrust, even when commanded, on steps first_step ..
/// first_step + steps − 1.
struct MissedThrust {
  int first_step = -1;  ///< −1: none
  int steps = 0;
  bool misses(int k) const { return steps > 0 && k >= first_step && k < first_step + steps; }
};

/// A missed-thrust event injected as a fault (/fault/thruster), as the sim's thruster took it.
struct InjectedMissedThrust {
  std::uint32_t fault_id = 0;
  MissedThrust event;
  bool cancelled = false;
  std::string source;  ///< the node or tool that sent it
};

/// The MTE of an episode: k̂ uniform in [0, N); with `continues` the event goes on for another
/// step with probability p, at most `max_steps` steps in all (Sec. "Missed Thrust Events"); a
/// single MTE lasts one step. The last step is N − 1.
MissedThrust draw_missed_thrust(int segments, bool continues, double p_continue, int max_steps,
                                Random& rng);

}  // namespace corvus::sim::low_thrust
