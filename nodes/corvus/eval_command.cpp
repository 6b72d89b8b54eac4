// corvus eval: fly a policy over N seeded episodes in process and report the metrics
// (earth_imaging: seed paper 000; small_body: Tables 7-8 of seed paper 001, with the DSN outages
// of Sec. IV.D in process and the Sec. IV.F probabilities by ||diag P||).
//
// Under MPI (`mpirun -np R corvus eval ...`) every rank builds the env and the policy, the ranks
// fly the episodes share by share (policy/parallel/byte_archive.hpp: run_shared) and rank 0 alone
// prints the summary and writes the JSON, which is the same bytes for any R. A refusal met while
// setting up is agreed on (rank 0 prints it once); an episode that fails ends the run naming the
// rank.
//
// Progress (issue 16, --progress auto|always|never), on stderr so that stdout holds the summary
// alone: `auto` (the default) redraws one line on a terminal after each episode (at most 10 times
// a second) with a bar, episodes done, episodes/s and the ETA (nodes/corvus/progress.hpp), and
// prints nothing when stderr is not a terminal; `always` prints plain lines there instead
// ("eval: 40/100 episodes, 12.3 episodes/s, ETA 0:00:05", at each tenth of the episodes, after
// 10 s without one and at the last); `never` prints nothing. On R ranks rank 0 shows its own share
// of the episodes (the ranks do not exchange progress), labelled "eval (rank 0 of R)"; under an
// MPI launcher stderr is never taken for a terminal (what mpirun forwards it to is unknown).
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nodes/corvus/commands.hpp"
#include "nodes/corvus/mpi_world.hpp"
#include "nodes/corvus/progress.hpp"
#include "optimize/low_thrust_optimum.hpp"
#include "policy/eval/earth_imaging_eval.hpp"
#include "policy/eval/low_thrust_eval.hpp"
#include "policy/eval/network_policy.hpp"
#include "policy/eval/small_body_eval.hpp"
#include "policy/parallel/communicator.hpp"
#include "policy/policy_file.hpp"
#include "sim/base/atomic_file.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::cli {
namespace {

struct EvalOptions {
  std::string scenario = "earth_imaging";
  std::string scenario_file;
  std::string safety_spec;
  std::string policy = "baseline";
  int episodes = 100;
  std::uint64_t seed = 1000;
  std::string shield = "on";
  std::vector<std::string> overrides;
  std::string json;
  bool record_score = false;
  std::vector<std::string> outages;  // small_body: STATION:START_S:DURATION_S
  std::vector<int> remove_windows;   // small_body: 1-based windows of the prescribed schedule
  std::optional<int> missed_thrust_start_step;  // low_thrust: an injected missed-thrust event
  int missed_thrust_steps = 1;
  bool missed_thrust_steps_given = false;
  std::string progress = "auto";
};

/// The ranks of an evaluation: `set_up` once every rank has its env and policy (agreed), after
/// which the episodes are exchanged; rank 0 (`writer`) alone prints and writes.
struct EvalRun {
  parallel::Communicator& comm;
  bool set_up = false;
  bool writer() const { return comm.rank() == 0; }
  /// Every rank is set up (or every rank throws the first failure: agree_on_failure).
  void agree_set_up() {
    parallel::agree_on_failure(comm, nullptr);
    set_up = true;
  }
};

/// Starts rank 0's progress over its episodes on stderr in `bar` (--progress: the top of this
/// file), and returns the evaluate_* callback that moves it (none when there is no bar).
std::function<void(int, int)> start_progress(std::optional<ProgressBar>& bar, const EvalRun& run,
                                             const EvalOptions& opts) {
  const bool terminal = is_terminal(stderr) && !parallel::launched_by_mpi();
  if (!run.writer() || opts.progress == "never" || (opts.progress == "auto" && !terminal))
    return {};
  const int ranks = run.comm.size();
  bar.emplace(ranks == 1 ? std::string("eval") : "eval (rank 0 of " + std::to_string(ranks) + ")",
              parallel::share_of(opts.episodes, 0, ranks).count(), "episodes", stderr, terminal);
  bar->set_columns(terminal_columns(stderr));
  return [&bar](int done, int) { bar->update(done); };
}

/// Stores the mean return as the policy file's evaluation score (--record-score).
void store_evaluation_score(const std::string& path, const std::vector<double>& returns) {
  policy::PolicyFile file = policy::load_policy_file(path);
  file.evaluation_score = policy::aggregate(returns).mean;
  policy::save_policy_file(file, path);
  std::printf("recorded evaluation score %.6g in %s\n", file.evaluation_score, path.c_str());
}

/// Writes the JSON (--json) and stores the mean return (--record-score) of an evaluation.
template <class Episodes>
int report(const EvalRun& run, const EvalOptions& opts, bool policy_file,
           const std::string& summary, const std::string& json, const Episodes& episodes) {
  if (!run.writer()) return 0;
  std::fputs(summary.c_str(), stdout);
  if (!opts.json.empty()) {
    write_file_atomically(opts.json, json);
    std::printf("wrote %s\n", opts.json.c_str());
  }
  if (opts.record_score && policy_file) {
    std::vector<double> returns;
    for (const auto& e : episodes) returns.push_back(e.episode_return);
    store_evaluation_score(opts.policy, returns);
  }
  return 0;
}

/// The shield of --safety-spec, or the scenario's own.
shield::Shield safety_shield(const EvalOptions& opts, const char* scenario) {
  return opts.safety_spec.empty() ? shield::Shield::embedded(scenario)
                                  : shield::Shield::from_file(opts.safety_spec);
}

/// `corvus eval --scenario small_body`: Tables 7 and 8 of seed paper 001.
int run_small_body_eval(EvalRun& run, const EvalOptions& opts, bool policy_file) {
  const policy::SmallBodySetup setup =
      policy::load_small_body_setup(opts.scenario_file, opts.overrides);
  policy::SmallBodyEnv env(setup, safety_shield(opts, "small_body"),
                           policy::SmallBodyEnvOptions{opts.shield == "on"});
  // Sec. IV.D: the outages, checked before anything runs. --remove-window N is an outage of all
  // stations over window N of the prescribed schedule (no outage is set on the env yet).
  std::vector<sim::DsnOutage> outages;
  for (const std::string& spec : opts.outages)
    outages.push_back(policy::parse_small_body_outage(spec));
  const sim::small_body::DsnSchedule prescribed(env.scenario().dsn_schedule);
  for (const int n : opts.remove_windows)
    outages.push_back(policy::small_body_window_outage(prescribed, n));
  if (outages.size() > static_cast<std::size_t>(sim::max_dsn_outages))
    throw config::ConfigError("--outage/--remove-window: " + std::to_string(outages.size()) +
                              " outages, at most " + std::to_string(sim::max_dsn_outages));
  std::unique_ptr<policy::SmallBodyPolicy> pi =
      opts.policy == "random"     ? policy::make_small_body_random_policy()
      : opts.policy == "baseline" ? policy::make_small_body_baseline_policy()
                                  : policy::make_small_body_network_policy(opts.policy, env);
  run.agree_set_up();
  std::optional<ProgressBar> bar;
  policy::SmallBodyEvalResult result = policy::evaluate_small_body(
      env, *pi, opts.episodes, opts.seed, outages, run.comm, start_progress(bar, run, opts));
  if (bar) bar->finish();
  result.shield_enabled = opts.shield == "on";
  return report(run, opts, policy_file, policy::format_small_body_summary(result),
                policy::small_body_eval_json(result), result.episodes);
}

/// Seed paper 002: the deterministic trajectory (Table 5) or a Monte Carlo over seeds (Table 6)
/// in the scenario's environment; the shield (eq. 8's limiter) is off unless --shield on.
int run_low_thrust_eval(EvalRun& run, const EvalOptions& opts, bool policy_file,
                        bool shield_given) {
  if (!opts.outages.empty() || !opts.remove_windows.empty())
    throw config::ConfigError(std::string(opts.outages.empty() ? "--remove-window" : "--outage") +
                              ": only for --scenario small_body");
  if (!opts.safety_spec.empty())
    throw config::ConfigError("--safety-spec: low_thrust's shield is eq. 8's limiter, no spec");
  if (opts.policy == "random")
    throw config::ConfigError("--policy random: not for low_thrust (use baseline: no thrust)");
  const sim::LowThrustScenario scenario =
      sim::load_low_thrust_scenario(opts.scenario_file, opts.overrides);
  const bool shield = shield_given && opts.shield == "on";
  policy::LowThrustEnvOptions env_options{shield};
  if (opts.missed_thrust_start_step) {
    if (*opts.missed_thrust_start_step >= scenario.segments)
      throw config::ConfigError("--missed-thrust-start-step: expected a segment below N = " +
                                std::to_string(scenario.segments));
    env_options.missed_thrust_fault =
        sim::low_thrust::MissedThrust{*opts.missed_thrust_start_step, opts.missed_thrust_steps};
  } else if (opts.missed_thrust_steps_given) {
    throw config::ConfigError("--missed-thrust-steps: given without --missed-thrust-start-step");
  }
  policy::LowThrustEnv env(scenario, env_options);
  std::unique_ptr<policy::LowThrustPolicy> pi =
      policy_file ? policy::make_low_thrust_network_policy(opts.policy, true)
                  : policy::make_low_thrust_coast_policy();
  run.agree_set_up();
  std::optional<ProgressBar> bar;
  policy::LowThrustEvalResult result = policy::evaluate_low_thrust(
      env, *pi, opts.episodes, opts.seed, run.comm, start_progress(bar, run, opts));
  if (bar) bar->finish();
  result.shield_enabled = shield;
  // The optimality gap of a policy file against the optimum of the problem it flew (issue 14):
  // only the unperturbed transcription has a deterministic optimum.
  if (run.writer() && policy_file &&
      scenario.environment == sim::LowThrustEnvironment::unperturbed &&
      !env_options.missed_thrust_fault) {
    optimize::LowThrustOptimumOptions o;
    o.terminal_tolerance = scenario.success_tolerance;
    const optimize::LowThrustOptimum best = optimize::optimize_low_thrust(scenario, o);
    if (!best.converged)
      throw std::runtime_error("the optimum for the optimality gap did not converge (" +
                               best.status + ")");
    result.optimum = policy::LowThrustOptimumReference{best.final_mass * scenario.units.mass_kg,
                                                       o.terminal_tolerance, "nlopt_slsqp"};
  }
  return report(run, opts, policy_file, policy::format_low_thrust_summary(result),
                policy::low_thrust_eval_json(result), result.episodes);
}

/// The evaluation `corvus eval` asks for, on the ranks of `run`.
int run_eval(EvalRun& run, EvalOptions& opts, bool shield_given, bool mte_steps_given) {
  opts.missed_thrust_steps_given = mte_steps_given;
  if (opts.scenario != "low_thrust" &&
      (opts.missed_thrust_start_step || opts.missed_thrust_steps_given))
    throw config::ConfigError(
        "--missed-thrust-start-step/--missed-thrust-steps: only for "
        "--scenario low_thrust");
  const bool policy_file = opts.policy != "random" && opts.policy != "baseline";
  if (opts.record_score && !policy_file)
    throw config::ConfigError("--record-score: needs --policy to be a policy file");
  if (opts.scenario == "small_body") return run_small_body_eval(run, opts, policy_file);
  if (opts.scenario == "low_thrust")
    return run_low_thrust_eval(run, opts, policy_file, shield_given);
  if (!opts.outages.empty() || !opts.remove_windows.empty())
    throw config::ConfigError(std::string(opts.outages.empty() ? "--remove-window" : "--outage") +
                              ": only for --scenario small_body");
  const sim::EarthImagingScenario scenario =
      sim::load_earth_imaging_scenario(opts.scenario_file, opts.overrides);
  policy::EarthImagingEnv env(scenario, safety_shield(opts, "earth_imaging"),
                              policy::EarthImagingEnvOptions{opts.shield == "on"});
  std::unique_ptr<policy::EarthImagingPolicy> pi =
      opts.policy == "random"     ? policy::make_random_policy()
      : opts.policy == "baseline" ? policy::make_baseline_policy()
                                  : policy::make_earth_imaging_network_policy(opts.policy);
  run.agree_set_up();
  std::optional<ProgressBar> bar;
  policy::EarthImagingEvalResult result = policy::evaluate_earth_imaging(
      env, *pi, opts.episodes, opts.seed, run.comm, start_progress(bar, run, opts));
  if (bar) bar->finish();
  result.shield_enabled = opts.shield == "on";
  return report(run, opts, policy_file, policy::format_earth_imaging_summary(result),
                policy::earth_imaging_eval_json(result), result.episodes);
}

}  // namespace

Command add_eval_command(CLI::App& app) {
  auto opts = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate a policy over seeded episodes in process");
  // A repeated option takes its last value, so scripts/run's defaults can be overridden.
  cmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("--scenario", opts->scenario, "Scenario name")
      ->check(CLI::IsMember({"earth_imaging", "small_body", "low_thrust"}))
      ->capture_default_str();
  cmd->add_option("--scenario-file", opts->scenario_file,
                  "Scenario YAML replacing the built-in defaults")
      ->check(CLI::ExistingFile);
  cmd->add_option("--safety-spec", opts->safety_spec, "Safety-spec YAML replacing the built-in one")
      ->check(CLI::ExistingFile);
  cmd->add_option("--policy", opts->policy, "baseline, random, or a policy file")
      ->check(CLI::IsMember({"baseline", "random"}) | CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--episodes", opts->episodes, "Number of episodes")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "Seed of the first episode (then seed+1, ...)")
      ->check(unsigned_64())
      ->capture_default_str();
  CLI::Option* shield_option =
      cmd->add_option("--shield", opts->shield,
                      "Safety shield on or off (low_thrust: off unless given)")
          ->check(CLI::IsMember({"on", "off"}))
          ->capture_default_str();
  cmd->add_option("--set", opts->overrides, "Override a scenario key: key.path=value")->take_all();
  cmd->add_option("--json", opts->json, "Write per-episode and aggregate metrics as JSON");
  cmd->add_flag("--record-score", opts->record_score,
                "Store the mean return as the policy file's evaluation score");
  // Both repeatable (every value applies), unlike the options above.
  cmd->add_option("--outage", opts->outages,
                  "small_body: DSN outage STATION:START_S:DURATION_S in every episode (STATION "
                  "canberra, goldstone, madrid or all; sim seconds); repeatable")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--remove-window", opts->remove_windows,
                  "small_body: remove downlink window N (1-based) of the prescribed schedule, "
                  "all stations (Sec. IV.D removes the third); repeatable")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--missed-thrust-start-step", opts->missed_thrust_start_step,
                  "low_thrust: inject a missed-thrust event from this segment in every episode "
                  "(as /fault/thruster and the ground's missed_thrust_start_step do)")
      ->check(CLI::Range(0, 1'000'000'000));
  CLI::Option* mte_steps = cmd->add_option("--missed-thrust-steps", opts->missed_thrust_steps,
                                           "low_thrust: the injected event's length in segments")
                               ->check(CLI::Range(1, 10'000))
                               ->capture_default_str();
  cmd->add_option("--progress", opts->progress,
                  "auto: a progress bar on stderr when it is a terminal, else nothing; always: "
                  "the bar, or plain lines when not a terminal; never: nothing")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();

  return [opts, shield_option, mte_steps]() {
    RunWorld world;
    EvalRun run{world.communicator()};
    return world.run([&] {
      try {
        return run_eval(run, *opts, shield_option->count() > 0, mte_steps->count() > 0);
      } catch (...) {
        // A failure before every rank was set up is agreed on; one after is every rank's alike
        // (the report) or has ended the run already (an episode's).
        if (!run.set_up) parallel::agree_on_failure(run.comm, std::current_exception());
        throw;
      }
    });
  };
}

}  // namespace corvus::cli
