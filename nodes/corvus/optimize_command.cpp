// corvus optimize: the deterministic optimum of a scenario's own transcription by NLopt's SLSQP
// (optimize/low_thrust_optimum.hpp), printed as the final mass, the terminal residuals and the
// ΔV profile; `--json FILE` writes the same as JSON (written whole, or not at all).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nodes/corvus/commands.hpp"
#include "optimize/low_thrust_optimum.hpp"
#include "sim/base/atomic_file.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::cli {
namespace {

struct OptimizeOptions {
  std::string scenario = "low_thrust";
  std::string scenario_file;
  std::vector<std::string> overrides;
  std::optional<double> tolerance;
  int max_evaluations = 20000;
  std::string json;
};

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

int run(const OptimizeOptions& o) {
  const sim::LowThrustScenario scenario =
      sim::load_low_thrust_scenario(o.scenario_file, o.overrides);
  optimize::LowThrustOptimumOptions options;
  options.terminal_tolerance = o.tolerance.value_or(scenario.success_tolerance);
  // Relative errors of position and velocity: 1 (100 %) already accepts any arrival.
  if (!std::isfinite(options.terminal_tolerance) || options.terminal_tolerance <= 0.0 ||
      options.terminal_tolerance > 1.0)
    throw config::ConfigError("optimize --tolerance: expected a finite value in (0, 1]");
  options.max_evaluations = o.max_evaluations;
  const optimize::LowThrustOptimum r = optimize::optimize_low_thrust(scenario, options);

  const double kg = scenario.units.mass_kg;
  const double m_s = scenario.units.velocity_km_s * 1000.0;
  std::printf("corvus optimize: low_thrust, N = %d, t_f = %.2f d, terminal tolerance %.3g\n",
              scenario.segments, scenario.transfer_time * scenario.units.time_s / 86400.0,
              options.terminal_tolerance);
  std::printf("  SLSQP: %s after %d evaluations\n", r.status.c_str(), r.evaluations);
  std::printf("  final mass            %.3f kg (propellant %.3f kg)\n", r.final_mass * kg,
              (1.0 - r.final_mass) * kg);
  std::printf("  terminal residuals    |Δr_f|/r_d %.4g ‰, |Δv_f|/v_d %.4g ‰\n",
              r.error.position * 1e3, r.error.velocity * 1e3);
  std::printf("  eq. 8                 max |ΔV_k| / ΔV_max,k = %.6f\n", r.worst_bound_ratio);
  std::printf("  trajectory hash       %s\n", hex(r.trajectory_hash).c_str());
  std::printf("  %4s %12s %12s\n", "k", "|ΔV_k| m/s", "ΔV_max,k m/s");
  for (std::size_t k = 0; k < r.impulses.size(); ++k)
    std::printf("  %4zu %12.3f %12.3f\n", k, r.impulses[k].norm() * m_s, r.max_impulses[k] * m_s);
  std::printf("  %4s %12.3f %12s (eq. 11)\n", "N", r.final_impulse.norm() * m_s, "");

  if (!o.json.empty()) {
    nlohmann::json j;
    j["scenario"] = "low_thrust";
    j["environment"] = "unperturbed";
    j["segments"] = scenario.segments;
    j["terminal_tolerance"] = options.terminal_tolerance;
    j["solver"] = "nlopt_slsqp";
    j["status"] = r.status;
    j["converged"] = r.converged;
    j["evaluations"] = r.evaluations;
    j["final_mass_kg"] = r.final_mass * kg;
    j["position_error"] = r.error.position;
    j["velocity_error"] = r.error.velocity;
    j["worst_bound_ratio"] = r.worst_bound_ratio;
    j["trajectory_hash"] = hex(r.trajectory_hash);
    nlohmann::json dv = nlohmann::json::array();
    for (std::size_t k = 0; k < r.impulses.size(); ++k)
      dv.push_back({{"k", k},
                    {"delta_v_m_s", {r.impulses[k].x() * m_s, r.impulses[k].y() * m_s,
                                     r.impulses[k].z() * m_s}},
                    {"magnitude_m_s", r.impulses[k].norm() * m_s},
                    {"max_impulse_m_s", r.max_impulses[k] * m_s}});
    j["impulses"] = dv;
    j["final_impulse_m_s"] = {r.final_impulse.x() * m_s, r.final_impulse.y() * m_s,
                              r.final_impulse.z() * m_s};
    write_file_atomically(o.json, j.dump(2) + "\n");
    std::printf("  wrote %s\n", o.json.c_str());
  }
  if (!r.converged) {
    std::fprintf(stderr, "corvus optimize: SLSQP did not converge (%s); the point above is not an optimum\n", r.status.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

Command add_optimize_command(CLI::App& app) {
  auto o = std::make_shared<OptimizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "optimize", "The deterministic optimum of a scenario's transcription (NLopt SLSQP)");
  cmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("--scenario", o->scenario, "Scenario name (low_thrust)")
      ->check(CLI::IsMember({"low_thrust"}))
      ->capture_default_str();
  cmd->add_option("--scenario-file", o->scenario_file,
                  "Scenario YAML replacing the built-in defaults")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->overrides, "Override a scenario key: key.path=value")->take_all();
  cmd->add_option("--tolerance", o->tolerance,
                  "Bound on both relative terminal errors (default: the scenario's "
                  "success_tolerance)")
      ->check(non_empty());
  cmd->add_option("--max-evaluations", o->max_evaluations, "SLSQP's evaluation limit")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--json", o->json, "Also write the optimum as JSON to this file");
  return [o] { return run(*o); };
}

}  // namespace corvus::cli
