// The sim's intake of /fsw/config for the step it flies (every scenario's sim node): taking the
// configuration of step k and waiting for it in lockstep. Runner side: it polls the DDS layer's
// shutdown flag and books late configurations in the mission statistics.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "corvus/msg/fsw.h"
#include "nodes/dds/shutdown.hpp"
#include "nodes/graph/mission_stats.hpp"
#include "nodes/graph/source_gate.hpp"
#include "nodes/step/node_runtime.hpp"

namespace corvus::graph {

/// Takes every waiting /fsw/config sample of the launch's executive (`sources`; others are
/// rejected); a well-formed one (per `check`) of step k, the step
/// being flown and not flown yet (`flown`), is copied to `out` and true returned. One of a step
/// already flown is counted late; others are logged and dropped.
template <class R, class Check>
bool take_step_config(R& reader, msg::FswConfig& scratch, msg::FswConfig& out, std::int64_t k,
                      bool flown, MissionGraphStats& stats, SourceGate& sources, NodeLog& log,
                      Check&& check) {
  bool got = false;
  while (take_from_writer(reader, scratch, sources, log)) {
    const std::int64_t s = scratch.header().step();
    if (auto why = check(scratch)) {
      log.reject(reader.topic().name, s, *why);
    } else if (s < k || (s == k && flown)) {
      stats.config_late();
      log.reject(reader.topic().name, s, "late: step already flown");
    } else if (s > k) {
      log.reject(reader.topic().name, s, "not the step being flown (" + std::to_string(k) + ")");
    } else {
      out = scratch;
      got = true;
    }
  }
  return got;
}

/// Lockstep: waits for the configuration of the step just published, calling take() on every
/// wake-up (or every 20 ms) until it returns true, `deadline` passes or a shutdown is requested.
/// Returns whether take() got one.
template <class Take>
bool await_step_config(Wakeup& wake, std::chrono::steady_clock::time_point deadline, Take&& take) {
  bool have = false;
  while (!have && !dds::shutdown_requested() && std::chrono::steady_clock::now() < deadline) {
    wake.wait(std::chrono::milliseconds(20));
    have = take();
  }
  return have;
}

}  // namespace corvus::graph
