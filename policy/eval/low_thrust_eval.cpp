#include "policy/eval/low_thrust_eval.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "policy/eval/earth_imaging_eval.hpp"  // aggregate
#include "policy/eval/episode_records.hpp"
#include "policy/network/policy_runner.hpp"
#include "policy/parallel/byte_archive.hpp"
#include "sim/base/code_version.hpp"

namespace corvus::policy {
namespace {

std::vector<std::string> strings_of(std::span<const std::string_view> names) {
  return {names.begin(), names.end()};
}

class NetworkPolicy final : public LowThrustPolicy {
 public:
  NetworkPolicy(const std::string& path, bool deterministic)
      : runner_(path, "low_thrust", strings_of(low_thrust_observation_names),
                strings_of(low_thrust_action_names), ActionHead::gaussian),
        name_(std::filesystem::path(path).filename().string()),
        deterministic_(deterministic) {}
  std::string name() const override { return name_; }
  void begin_episode(std::uint64_t seed) override { rng_.reseed(seed ^ kSampleStreamSalt); }
  std::array<double, 3> act(std::span<const double, low_thrust_observation_size> o) override {
    const PolicyInference::Output out = runner_.act(o, deterministic_, &rng_);
    return {out.continuous[0], out.continuous[1], out.continuous[2]};
  }

 private:
  PolicyRunner runner_;
  std::string name_;
  bool deterministic_;
  sim::Random rng_;
};

class CoastPolicy final : public LowThrustPolicy {
 public:
  std::string name() const override { return "coast"; }
  std::array<double, 3> act(std::span<const double, low_thrust_observation_size>) override {
    return {0.0, 0.0, 0.0};
  }
};

}  // namespace

std::unique_ptr<LowThrustPolicy> make_low_thrust_network_policy(const std::string& path,
                                                                bool deterministic) {
  return std::make_unique<NetworkPolicy>(path, deterministic);
}

std::unique_ptr<LowThrustPolicy> make_low_thrust_coast_policy() {
  return std::make_unique<CoastPolicy>();
}

LowThrustMetricsAccumulator::LowThrustMetricsAccumulator(std::uint64_t seed,
                                                         const sim::LowThrustScenario& scenario)
    : velocity_m_s_(scenario.units.velocity_km_s * 1e3), mass_kg_(scenario.units.mass_kg) {
  m_.seed = seed;
  m_.final_mass_kg = mass_kg_;
  const auto n = static_cast<std::size_t>(scenario.segments);
  m_.impulse_m_s.reserve(n + 1);
  m_.delta_v_m_s.reserve(n + 1);
  m_.position_au.reserve(n + 1);
  m_.position_au.push_back(
      {scenario.earth_position.x(), scenario.earth_position.y(), scenario.earth_position.z()});
}

void LowThrustMetricsAccumulator::add(const sim::LowThrustStepInfo& info) {
  const sim::LowThrustStepRecord& r = info.record;
  const sim::LowThrustStepOutcome& o = info.outcome;
  ++m_.steps;
  m_.episode_return += o.reward;
  m_.impulse_violation += o.impulse_violation;
  m_.shield_overrides += info.shield_override ? 1 : 0;
  m_.missed_thrust_steps += r.missed_thrust ? 1 : 0;
  if (r.missed_thrust && m_.missed_thrust_start < 0)
    m_.missed_thrust_start = static_cast<int>(r.step);
  m_.impulse_m_s.push_back(r.applied.norm() * velocity_m_s_);
  const Eigen::Vector3d u = r.applied * velocity_m_s_;
  m_.delta_v_m_s.push_back({u.x(), u.y(), u.z()});
  m_.position_au.push_back({r.position_after.x(), r.position_after.y(), r.position_after.z()});
  m_.final_mass_kg = r.mass_after * mass_kg_;
  if (r.final) {
    m_.impulse_m_s.push_back(r.rendezvous.delta_v.norm() * velocity_m_s_);
    const Eigen::Vector3d dv = r.rendezvous.delta_v * velocity_m_s_;
    m_.delta_v_m_s.push_back({dv.x(), dv.y(), dv.z()});
    m_.position_error = o.terminal_error.position;
    m_.velocity_error = o.terminal_error.velocity;
    m_.success = o.success;
  }
}

LowThrustEpisodeMetrics LowThrustMetricsAccumulator::finish(std::uint64_t trajectory_hash) const {
  LowThrustEpisodeMetrics m = m_;
  m.trajectory_hash = trajectory_hash;
  return m;
}

LowThrustEvalResult evaluate_low_thrust(LowThrustEnv& env, LowThrustPolicy& policy, int episodes,
                                        std::uint64_t seed, parallel::Communicator& comm,
                                        const std::function<void(int, int)>& on_episode) {
  LowThrustEvalResult result;
  result.policy = policy.name();
  result.environment = std::string(sim::low_thrust_environment_name(env.scenario().environment));
  result.success_tolerance = env.scenario().success_tolerance;
  result.initial_mass_kg = env.scenario().units.mass_kg;
  result.episodes = parallel::run_shared<LowThrustEpisodeMetrics>(
      comm, episodes, "eval",
      [&](int e) {
        const std::uint64_t s = seed + static_cast<std::uint64_t>(e);
        policy.begin_episode(s);
        auto o = env.reset(s);
        LowThrustMetricsAccumulator metrics(s, env.scenario());
        while (!env.done()) {
          const std::array<double, 3> a = policy.act(o);
          const LowThrustStepResult r = env.step(a);
          metrics.add(*r.info);
          o = r.observation;
        }
        return metrics.finish(env.trajectory_hash());
      },
      on_episode);
  // The faults are latched once, when the env is built: every rank's record is the same.
  result.faults = env.faults();
  return result;
}

std::string low_thrust_eval_json(const LowThrustEvalResult& r) {
  nlohmann::ordered_json j;
  j["scenario"] = "low_thrust";
  j["environment"] = r.environment;
  j["policy"] = r.policy;
  j["shield"] = r.shield_enabled;
  j["code_version"] = build_code_version();
  std::vector<double> mass;
  std::vector<double> dr;
  std::vector<double> dv;
  std::vector<double> ret;
  int successes = 0;
  nlohmann::ordered_json eps = nlohmann::json::array();
  for (const LowThrustEpisodeMetrics& e : r.episodes) {
    mass.push_back(e.final_mass_kg);
    dr.push_back(e.position_error);
    dv.push_back(e.velocity_error);
    ret.push_back(e.episode_return);
    successes += e.success ? 1 : 0;
    nlohmann::ordered_json je;
    je["seed"] = e.seed;
    je["return"] = e.episode_return;
    je["steps"] = e.steps;
    je["final_mass_kg"] = e.final_mass_kg;
    je["position_error"] = e.position_error;
    je["velocity_error"] = e.velocity_error;
    je["success"] = e.success;
    je["impulse_violation"] = e.impulse_violation;
    je["shield_overrides"] = e.shield_overrides;
    je["missed_thrust_steps"] = e.missed_thrust_steps;
    je["missed_thrust_start"] = e.missed_thrust_start;
    je["impulse_m_s"] = e.impulse_m_s;
    je["delta_v_m_s"] = e.delta_v_m_s;
    je["position_au"] = e.position_au;
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(e.trajectory_hash));
    je["trajectory_hash"] = hash;
    eps.push_back(je);
  }
  nlohmann::ordered_json agg;
  const auto put = [&agg](const char* name, const std::vector<double>& v) {
    const Aggregate a = aggregate(v);
    agg[name] = {{"mean", a.mean}, {"std", a.std}, {"ci95", a.ci95}};
  };
  put("final_mass_kg", mass);
  put("position_error", dr);
  put("velocity_error", dv);
  put("return", ret);
  agg["success_rate"] =
      r.episodes.empty() ? 0.0 : static_cast<double>(successes) / r.episodes.size();
  j["aggregate"] = agg;
  nlohmann::ordered_json faults = nlohmann::json::array();
  for (const sim::low_thrust::InjectedMissedThrust& f : r.faults)
    faults.push_back({{"topic", "/fault/thruster"},
                      {"fault_id", f.fault_id},
                      {"start_step", f.event.first_step},
                      {"steps", f.event.steps},
                      {"cancelled", f.cancelled},
                      {"source", f.source}});
  j["faults"] = faults;
  if (r.optimum) {
    const double mean_mass = aggregate(mass).mean;
    const double m0 = r.initial_mass_kg;
    j["optimum"] = {
        {"solver", r.optimum->solver},
        {"terminal_tolerance", r.optimum->terminal_tolerance},
        {"final_mass_kg", r.optimum->final_mass_kg},
        {"gap_kg", r.optimum->final_mass_kg - mean_mass},
        {"gap_percent", 100.0 * (r.optimum->final_mass_kg - mean_mass) / r.optimum->final_mass_kg},
        {"propellant_excess_percent", 100.0 * ((m0 - mean_mass) - (m0 - r.optimum->final_mass_kg)) /
                                          (m0 - r.optimum->final_mass_kg)}};
  }
  j["episodes"] = eps;
  return j.dump(2) + "\n";
}

std::string format_low_thrust_summary(const LowThrustEvalResult& r) {
  std::vector<double> mass;
  std::vector<double> dr;
  std::vector<double> dv;
  int successes = 0;
  for (const LowThrustEpisodeMetrics& e : r.episodes) {
    mass.push_back(e.final_mass_kg);
    dr.push_back(e.position_error * 1e3);
    dv.push_back(e.velocity_error * 1e3);
    successes += e.success ? 1 : 0;
  }
  const Aggregate m = aggregate(mass);
  const Aggregate a = aggregate(dr);
  const Aggregate b = aggregate(dv);
  char text[512];
  std::snprintf(text, sizeof text,
                "low_thrust, environment %s, policy %s, shield %s, %zu episode(s)\n"
                "  final mass      %.2f ± %.2f kg\n"
                "  Δr_f / r_d      %.3f ± %.3f ‰\n"
                "  Δv_f / v_d      %.3f ± %.3f ‰\n"
                "  success         %.1f %% (both below %g)\n",
                r.environment.c_str(), r.policy.c_str(), r.shield_enabled ? "on" : "off",
                r.episodes.size(), m.mean, m.std, a.mean, a.std, b.mean, b.std,
                r.episodes.empty() ? 0.0 : 100.0 * successes / r.episodes.size(),
                r.success_tolerance);
  std::string out = text;
  if (r.optimum) {
    const double gap = r.optimum->final_mass_kg - m.mean;
    std::snprintf(text, sizeof text,
                  "  optimum         %.2f kg (corvus optimize, %s, tolerance %g): gap %.2f kg "
                  "(%.2f %%)\n",
                  r.optimum->final_mass_kg, r.optimum->solver.c_str(),
                  r.optimum->terminal_tolerance, gap, 100.0 * gap / r.optimum->final_mass_kg);
    out += text;
  }
  return out;
}

}  // namespace corvus::policy
