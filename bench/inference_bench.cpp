// Micro-benchmarks of the learned policy: single-observation inference of a 12 -> 96 -> 96 -> 4
// categorical actor-critic (deterministic and sampled act(), which also evaluates the critic; and
// the actor's forward pass alone), and the PPO loss and gradient on a 64-sample minibatch. Heap
// allocations per iteration are reported as a counter (inference must show 0).
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "nodes/corvus/allocation_counter.hpp"
#include "policy/network/actor_critic.hpp"
#include "policy/network/mlp_kernels.hpp"
#include "policy/ppo/ppo.hpp"
#include "sim/random.hpp"

namespace {

using namespace corvus;

policy::NetworkSpec inference_spec(policy::ActionHead head) {
  policy::NetworkSpec spec;
  spec.observation_size = 12;
  spec.action_size = 4;
  spec.head = head;
  spec.hidden = {96, 96};
  spec.activation = policy::Activation::tanh;
  return spec;
}

void BM_PolicyInference(benchmark::State& state, policy::ActionHead head, bool deterministic) {
  const policy::ActorCritic net(inference_spec(head));
  policy::ActorCriticParameters params = net.make_parameters();
  sim::Random rng(7);
  net.initialize(params, rng);
  policy::PolicyInference inference(net, params);
  std::array<double, 12> observation{};
  for (double& x : observation) x = rng.normal();
  std::uint64_t allocations = 0;
  for (auto _ : state) {
    const std::uint64_t before = heap_allocation_count();
    const auto out = inference.act(observation, deterministic, &rng);
    allocations += heap_allocation_count() - before;
    benchmark::DoNotOptimize(out.discrete);
    benchmark::DoNotOptimize(out.value);
    observation[0] = out.value * 1e-9;  // a data dependency between iterations
  }
  state.SetLabel(std::string(policy::mlp_kernels::chosen().name));  // the instruction set run
  state.counters["allocs_per_call"] =
      benchmark::Counter(static_cast<double>(allocations), benchmark::Counter::kAvgIterations);
}
BENCHMARK_CAPTURE(BM_PolicyInference, categorical_deterministic, policy::ActionHead::categorical,
                  true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PolicyInference, categorical_sampled, policy::ActionHead::categorical, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PolicyInference, gaussian_sampled, policy::ActionHead::gaussian, false)
    ->Unit(benchmark::kMicrosecond);

// The actor alone (what a deployed policy needs for its action): Mlp::forward of 12 -> 96 -> 96
// -> 4.
void BM_ActorForward(benchmark::State& state) {
  const policy::ActorCritic net(inference_spec(policy::ActionHead::categorical));
  policy::ActorCriticParameters params = net.make_parameters();
  sim::Random rng(7);
  net.initialize(params, rng);
  std::array<double, 12> observation{};
  for (double& x : observation) x = rng.normal();
  std::array<double, 4> logits{};
  std::vector<double> scratch(static_cast<std::size_t>(net.actor().scratch_size()));
  const std::span<const double> weights(params.actor.data(),
                                        static_cast<std::size_t>(params.actor.size()));
  std::uint64_t allocations = 0;
  for (auto _ : state) {
    const std::uint64_t before = heap_allocation_count();
    net.actor().forward(weights, observation, logits, scratch);
    allocations += heap_allocation_count() - before;
    benchmark::DoNotOptimize(logits.data());
    observation[0] = logits[0] * 1e-9;
  }
  state.SetLabel(std::string(policy::mlp_kernels::chosen().name));  // the instruction set run
  state.counters["allocs_per_call"] =
      benchmark::Counter(static_cast<double>(allocations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ActorForward)->Unit(benchmark::kMicrosecond);

void BM_PpoLossAndGradient(benchmark::State& state) {
  const policy::ActorCritic net(inference_spec(policy::ActionHead::categorical));
  policy::ActorCriticParameters params = net.make_parameters();
  sim::Random rng(8);
  net.initialize(params, rng);
  policy::PolicyInference inference(net, params);
  const int size = 64;
  policy::PpoMinibatch batch;
  batch.observations.resize(12, size);
  batch.discrete_actions.resize(size);
  batch.old_log_probs.resize(size);
  batch.old_values.resize(size);
  batch.advantages.resize(size);
  batch.returns.resize(size);
  for (int j = 0; j < size; ++j) {
    for (int i = 0; i < 12; ++i) batch.observations(i, j) = rng.normal();
    const auto out = inference.act({batch.observations.col(j).data(), 12}, false, &rng);
    batch.discrete_actions(j) = out.discrete;
    batch.old_log_probs(j) = out.log_prob + 0.1 * rng.normal();
    batch.old_values(j) = out.value;
    batch.advantages(j) = rng.normal();
    batch.returns(j) = out.value + rng.normal();
  }
  policy::PpoLossConfig config;
  config.entropy_coef = 0.01;
  config.value_clip_range = 0.2;
  policy::ActorCriticParameters gradient = net.make_parameters();
  for (auto _ : state) {
    const policy::PpoLossTerms terms =
        policy::ppo_loss_and_gradient(net, params, batch, config, gradient);
    benchmark::DoNotOptimize(terms.total);
    benchmark::DoNotOptimize(gradient.actor.data());
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(size), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PpoLossAndGradient)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
