#include "nodes/corvus/bench_support.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "nodes/dds/shm_cleanup.hpp"
#include "nodes/launch/launch_file.hpp"

#ifndef CORVUS_SOURCE_DIR
#error "CORVUS_SOURCE_DIR must name the source tree (nodes/corvus/CMakeLists.txt)"
#endif

extern char** environ;

namespace corvus::cli {

using Clock = std::chrono::steady_clock;

std::vector<std::string> environment_with(const std::vector<std::string>& overrides) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    const bool replaced = std::any_of(overrides.begin(), overrides.end(), [&](const auto& o) {
      const std::size_t eq = o.find('=');
      return entry.substr(0, eq + 1) == std::string_view(o).substr(0, eq + 1);
    });
    if (!replaced) env.emplace_back(entry);
  }
  env.insert(env.end(), overrides.begin(), overrides.end());
  return env;
}

launch::UniqueFd open_for_output(const std::string& path) {
  launch::UniqueFd fd(::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (!fd) throw launch::SystemError("open " + path, errno);
  return fd;
}

std::string source_tree_path(const std::string& relative) {
  return std::string(CORVUS_SOURCE_DIR) + "/" + relative;
}

std::string make_temp_directory(const std::string& prefix) {
  std::string path = "/tmp/" + prefix + "XXXXXX";
  if (::mkdtemp(path.data()) == nullptr) throw launch::SystemError("mkdtemp", errno);
  return path;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Waits for `child` to exit, up to `timeout`; its status, or nullopt while it still runs.
std::optional<launch::ExitStatus> wait_exit(launch::ChildProcess& child,
                                            std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (true) {
    if (auto status = child.try_reap()) return status;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd p{child.pidfd(), POLLIN, 0};
    (void)::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
  }
}

// Removes the files of these domains' SHM ports that no process holds any more (left by a pong or
// a node that was killed); never a live process's file (nodes/dds/shm_cleanup.hpp).
void clean_domains(int first, int count) {
  std::vector<std::string> stems;
  for (int d = first; d < first + count; ++d) {
    for (const std::uint32_t port : dds::shm_ports_of_domain(d))
      stems.push_back("fastrtps_port" + std::to_string(port));
  }
  dds::ShmCleanupOptions o;
  o.select = [&](std::string_view name) {
    return std::any_of(stems.begin(), stems.end(), [&](const std::string& stem) {
      return name.substr(0, stem.size()) == stem &&
             (name.size() == stem.size() || name[stem.size()] == '_');
    });
  };
  const dds::ShmCleanupReport report = dds::clean_stale_shm_files(o);
  for (const std::string& e : report.errors) std::fprintf(stderr, "corvus bench: %s\n", e.c_str());
}

Percentiles percentiles(std::vector<double>& values) {
  Percentiles p;
  p.count = values.size();
  if (values.empty()) return p;
  std::sort(values.begin(), values.end());
  const auto rank = [&](double q) {
    const auto r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
    return values[std::clamp<std::size_t>(r, 1, values.size()) - 1];
  };
  p.p50 = rank(0.50);
  p.p99 = rank(0.99);
  p.max = values.back();
  return p;
}

// A `corvus launch` run: the launcher is this executable, its output goes to `log`.
launch::ChildProcess spawn_launch(const std::vector<std::string>& args, int domain_id,
                                  const std::string& log) {
  launch::SpawnRequest request;
  request.argv = {launch::current_executable(), "launch"};
  request.argv.insert(request.argv.end(), args.begin(), args.end());
  request.environment = environment_with({"CORVUS_DOMAIN_ID=" + std::to_string(domain_id)});
  const launch::UniqueFd out = open_for_output(log);
  request.stdout_fd = out.get();
  request.stderr_fd = out.get();
  return launch::ChildProcess::spawn(request);
}

MissionSummary read_summary(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": no mission summary was written");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw std::runtime_error(path + ": not JSON");
  MissionSummary s;
  if (j.contains("episodes") && j["episodes"].is_array() && !j["episodes"].empty()) {
    const auto& e = j["episodes"][0];
    if (e.contains("trajectory_hash") && e["trajectory_hash"].is_string())
      s.trajectory_hash = e["trajectory_hash"].get<std::string>();
  }
  if (j.contains("graph") && j["graph"].is_object()) {
    const auto& g = j["graph"];
    if (g.contains("wall_s") && g["wall_s"].is_number()) s.loop_wall_s = g["wall_s"].get<double>();
    if (g.contains("steps") && g["steps"].is_number()) s.steps = g["steps"].get<int>();
    if (g.contains("time_mode") && g["time_mode"].is_string())
      s.time_mode = g["time_mode"].get<std::string>();
    if (g.contains("step_latency_ms") && g["step_latency_ms"].is_object()) {
      const auto& l = g["step_latency_ms"];
      if (l.contains("p50") && l.contains("p99") && l.contains("max") && l["p50"].is_number() &&
          l["p99"].is_number() && l["max"].is_number()) {
        Percentiles p;
        p.count = s.steps ? static_cast<std::size_t>(*s.steps) : 0;
        p.p50 = l["p50"].get<double>();
        p.p99 = l["p99"].get<double>();
        p.max = l["max"].get<double>();
        s.step_ms = p;
      }
    }
  }
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string hex_hash(std::uint64_t h) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

GraphRun run_launch(std::vector<std::string> args, const std::string& summary, int domain_id,
                    const std::string& log, int run, std::chrono::seconds timeout) {
  args.push_back("--summary");
  args.push_back(summary);
  const auto t0 = Clock::now();
  launch::ChildProcess launcher = spawn_launch(args, domain_id, log);
  const auto status = wait_exit(launcher, timeout);
  const double wall = seconds_since(t0);
  if (!status || !status->success()) {
    throw std::runtime_error(
        "corvus launch run " + std::to_string(run) + " " +
        (status ? status->describe()
                : "did not end within " + std::to_string(timeout.count()) + " s") +
        "; see " + log);
  }
  return {wall, read_summary(summary)};
}

}  // namespace corvus::cli
