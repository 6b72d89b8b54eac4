#include "nodes/executive/earth_imaging_executive.hpp"

#include <stdexcept>
#include <string>

namespace corvus::executive {

EarthImagingExecutive::EarthImagingExecutive(const EarthImagingExecutiveParams& params)
    : params_(params),
      modes_(ExecutiveParams{params.decision_step_s, params.safe_mode}),
      fsm_(params.requirements) {}

void EarthImagingExecutive::reset(std::uint64_t episode_seed) {
  fsm_.reset(params_.requirements.image_a_interval_s, params_.requirements.image_b_interval_s);
  switch_rng_.reseed(sim::derive_stream_seed(episode_seed, sim::streams::mode_switch));
  previous_mode_ = -1;
}

void EarthImagingExecutive::adopt_flown_state(int previous_mode, double time_since_image_a_s,
                                              double time_since_image_b_s) {
  if (previous_mode < -1 || previous_mode >= imaging_mode_count)
    throw std::out_of_range("earth_imaging executive: previous mode " +
                            std::to_string(previous_mode) + " is not in -1..3");
  previous_mode_ = previous_mode;
  fsm_.reset(time_since_image_a_s, time_since_image_b_s);
}

ExecutiveStep EarthImagingExecutive::step(int commanded_mode, bool target_in_view) {
  if (commanded_mode < 0 || commanded_mode >= imaging_mode_count)
    throw std::out_of_range("earth_imaging executive: mode " + std::to_string(commanded_mode) +
                            " is not in 0..3");
  ExecutiveStep s;
  s.commanded_mode = commanded_mode;
  // Mode-switch failure model (000 Sec. VI.A): a switch to a different mode fails with the
  // configured probability and the previous mode is kept for this step (our reading; unstated).
  int executed = commanded_mode;
  if (previous_mode_ >= 0 && commanded_mode != previous_mode_ &&
      switch_rng_.uniform() < params_.mode_switch_failure_probability) {
    executed = previous_mode_;
    s.mode_switch_failed = true;
  }
  s.mode_switch = previous_mode_ >= 0 && executed != previous_mode_;
  s.executed_mode = executed;
  previous_mode_ = executed;

  const auto mode = static_cast<ImagingMode>(executed);
  s.preferred = fsm_.preferred();
  s.config = modes_.configure(mode);
  const bool took = fsm_.advance(mode, target_in_view, params_.decision_step_s);
  s.image_a = took && mode == ImagingMode::image_a;
  s.image_b = took && mode == ImagingMode::image_b;
  s.matched_preference = took && s.preferred.contains(mode);
  return s;
}

}  // namespace corvus::executive
