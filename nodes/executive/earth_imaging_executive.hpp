// The earth_imaging executive (no DDS): the commanded mode becomes the configuration flown, after
// the stochastic mode-switch failure model (000 Sec. VI.A), and the imaging FSM (000 Fig. 3,
// eqs 2-4) keeps its counters. The in-process environment and the executive node both run this
// class step by step, which is what makes a graph run match an in-process run.
#pragma once

#include <cstdint>

#include "nodes/executive/imaging_fsm.hpp"
#include "nodes/executive/mode_executive.hpp"
#include "sim/random.hpp"

namespace corvus::executive {

struct EarthImagingExecutiveParams {
  double decision_step_s = 0.0;
  ImagingRequirements requirements;
  double mode_switch_failure_probability = 0.0;
  ImagingMode safe_mode = ImagingMode::charge;
};

/// What the executive decided for one decision step.
struct ExecutiveStep {
  int commanded_mode = 0;           ///< what the shield commanded
  int executed_mode = 0;            ///< what is flown (the previous mode if the switch failed)
  bool mode_switch = false;         ///< the executed mode differs from the previous one
  bool mode_switch_failed = false;  ///< a switch was attempted and failed
  PreferredModes preferred;         ///< eq. 4 at the start of the step
  bool image_a = false;             ///< eqs 2-3: an image of each type taken this step
  bool image_b = false;
  bool matched_preference = false;  ///< an image of the preferred type
  FswConfiguration config;          ///< what the sim applies
};

class EarthImagingExecutive {
 public:
  explicit EarthImagingExecutive(const EarthImagingExecutiveParams& params);

  /// Starts an episode: counters due (unstated in 000: both images are due at the start), no
  /// previous mode, and the switch-failure generator seeded from the episode seed.
  void reset(std::uint64_t episode_seed);

  /// Decision step: `target_in_view` is whether the step starts inside the viewing cone.
  ExecutiveStep step(int commanded_mode, bool target_in_view);
  /// Takes what the spacecraft flew as its state before a step: the mode of the step before
  /// (-1: none) and the imaging FSM's counters T_A, T_B. In one process they are the executive's
  /// own; through the graph the sim reports them (/sim/science), so steps the executive never saw
  /// (a link cut, the sim's watchdog flying its safe configuration) leave no stale state.
  void adopt_flown_state(int previous_mode, double time_since_image_a_s,
                         double time_since_image_b_s);

  /// The configuration flown when commands stop arriving (the declared safe mode).
  FswConfiguration safe_configuration() const { return modes_.configure_safe(); }

  const ImagingFsm& fsm() const { return fsm_; }
  int previous_mode() const { return previous_mode_; }
  const EarthImagingExecutiveParams& params() const { return params_; }

 private:
  EarthImagingExecutiveParams params_;
  ModeExecutive modes_;
  ImagingFsm fsm_;
  sim::Random switch_rng_;
  int previous_mode_ = -1;
};

}  // namespace corvus::executive
