// Statistics over the episodes of an evaluation result (any of policy/eval's *EvalResult types:
// a vector `episodes` whose elements carry `failed`).
#pragma once

namespace corvus::test {

/// Mean of field(episode) over the result's episodes.
template <class Result, class Field>
double mean_over_episodes(const Result& result, Field field) {
  double sum = 0.0;
  for (const auto& e : result.episodes) sum += static_cast<double>(field(e));
  return sum / static_cast<double>(result.episodes.size());
}

/// Number of episodes that ended in a failure.
template <class Result>
int failed_episodes(const Result& result) {
  int n = 0;
  for (const auto& e : result.episodes) n += e.failed ? 1 : 0;
  return n;
}

}  // namespace corvus::test
