#include "nodes/launch/launch_report.hpp"

#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace corvus::launch {
namespace {

std::string plural(std::size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

double round_ms(double s) {
  return static_cast<double>(static_cast<long long>(s * 1000.0 + 0.5)) / 1000.0;
}

}  // namespace

std::vector<std::string> node_summary_lines(const LaunchOutcome& outcome) {
  std::vector<std::string> lines;
  for (const NodeOutcome& n : outcome.nodes) {
    std::string line = n.name + ": " + plural(n.runs.size(), "run") + ", " +
                       plural(static_cast<std::size_t>(n.restarts), "respawn");
    if (n.runs.empty()) {
      line += ", never started";
    } else {
      const RunRecord& last = n.runs.back();
      line += ", last: " + (last.start_error.empty() ? last.status.describe() : "could not start");
      if (last.stopped_by_launcher) line += " (stopped by the launcher)";
    }
    double down = 0.0;
    for (const auto& [from, to] : n.downtime) down += to - from;
    if (!n.downtime.empty()) line += ", down " + seconds_text(down);
    if (!n.heartbeat_losses.empty())
      line += ", heartbeat lost " + plural(n.heartbeat_losses.size(), "time");
    if (n.failed) line += "; FAILED: " + n.failure;
    lines.push_back(line);
  }
  return lines;
}

std::string launch_report_json(const LaunchDescription& launch, const LaunchOutcome& outcome,
                               const std::string& started_at_utc) {
  using nlohmann::ordered_json;
  ordered_json doc;
  doc["launch"] = launch.name;
  doc["file"] = launch.file;
  doc["domain_id"] = launch.domain_id;
  doc["started_at"] = started_at_utc;
  doc["wall_time_s"] = round_ms(outcome.wall_time_s);
  doc["exit_code"] = outcome.exit_code;
  doc["result"] = outcome.exit_code == 0        ? "ok"
                  : outcome.interrupted_by != 0 ? "interrupted"
                                                : "failed";
  doc["reason"] = outcome.reason;
  doc["mission_completed"] = outcome.mission_completed;
  ordered_json nodes = ordered_json::object();
  for (const NodeOutcome& n : outcome.nodes) {
    ordered_json node;
    node["kind"] = n.kind;
    node["on_exit"] = n.shutdown_on_exit ? "shutdown" : "continue";
    node["restarts"] = n.restarts;
    node["failed"] = n.failed;
    if (n.failed) node["failure"] = n.failure;
    ordered_json runs = ordered_json::array();
    for (const RunRecord& r : n.runs) {
      ordered_json run;
      run["pid"] = r.pid;
      run["start_s"] = round_ms(r.start_s);
      run["end_s"] = round_ms(r.end_s);
      if (!r.start_error.empty()) {
        run["start_error"] = r.start_error;
      } else if (r.status.signal != 0) {
        run["exit_code"] = nullptr;
        run["signal"] = signal_name(r.status.signal);
      } else {
        run["exit_code"] = r.status.code;
        run["signal"] = nullptr;
      }
      run["stopped_by_launcher"] = r.stopped_by_launcher;
      if (r.strongest_signal_sent != 0) run["signal_sent"] = signal_name(r.strongest_signal_sent);
      runs.push_back(std::move(run));
    }
    node["runs"] = std::move(runs);
    ordered_json down = ordered_json::array();
    double total = 0.0;
    for (const auto& [from, to] : n.downtime) {
      down.push_back(ordered_json::array({round_ms(from), round_ms(to)}));
      total += to - from;
    }
    node["downtime_s"] = std::move(down);
    node["total_downtime_s"] = round_ms(total);
    ordered_json losses = ordered_json::array();
    for (const HeartbeatLoss& l : n.heartbeat_losses) {
      ordered_json loss;
      loss["at_s"] = round_ms(l.at_s);
      loss["step"] = l.step;
      loss["reason"] = l.reason;
      loss["back_after_s"] = l.back_after_s < 0.0 ? ordered_json() : ordered_json(round_ms(l.back_after_s));
      loss["action"] = l.action;
      losses.push_back(std::move(loss));
    }
    node["heartbeat_losses"] = std::move(losses);
    nodes[n.name] = std::move(node);
  }
  doc["nodes"] = std::move(nodes);
  doc["shm_removed"] = outcome.shm_removed;
  return doc.dump(2) + "\n";
}

std::string launch_report_path(const std::string& summary_path) {
  std::filesystem::path p(summary_path);
  const std::string stem = p.extension() == ".json" ? p.stem().string() : p.filename().string();
  return (p.parent_path() / (stem + ".launch_report.json")).string();
}

FileStamp file_stamp(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return FileStamp{};
  return FileStamp{
      true, static_cast<unsigned long long>(st.st_ino),
      static_cast<long long>(st.st_mtim.tv_sec) * 1'000'000'000LL + st.st_mtim.tv_nsec};
}

std::optional<std::string> read_file_if_changed(const std::string& path, const FileStamp& before) {
  const FileStamp now = file_stamp(path);
  if (!now.exists || now == before) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return buffer.str();
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  if (::gmtime_r(&now, &tm) == nullptr) return "";
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string mission_summary_text(const std::string& summary_json, const std::string& source) {
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(summary_json);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(source + ": not JSON: " + e.what());
  }
  if (!j.contains("episodes") || !j["episodes"].is_array() || j["episodes"].size() != 1)
    throw std::runtime_error(source + ": episodes: expected the one episode of a mission");
  const nlohmann::ordered_json& e = j["episodes"][0];
  std::ostringstream out;
  char line[256];
  const auto text = [&](const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string("?");
  };
  // The scenario's own setting: earth_imaging's site, low_thrust's environment.
  const bool has_site = j.contains("site") || !j.contains("environment");
  std::snprintf(line, sizeof line, "%s  %s=%s  policy=%s  shield=%s  seed=%s  (one mission)\n",
                text("scenario").c_str(), has_site ? "site" : "environment",
                text(has_site ? "site" : "environment").c_str(), text("policy").c_str(),
                j.value("shield", false) ? "on" : "off",
                e.value("seed", nlohmann::json()).dump().c_str());
  out << line;
  std::snprintf(line, sizeof line, "%-30s %14s\n", "metric", "value");
  out << line << std::string(45, '-') << "\n";
  for (const auto& [key, value] : e.items()) {
    if (!value.is_number() || key == "seed") continue;
    std::snprintf(line, sizeof line, "%-30s %14.6g\n", key.c_str(), value.get<double>());
    out << line;
  }
  out << std::string(45, '-') << "\n";
  if (e.contains("success") && e["success"].is_boolean())
    out << "success: " << (e["success"].get<bool>() ? "yes" : "no") << "\n";
  if (!e.contains("success") || e.contains("failure"))
    out << "failure: " << e.value("failure", std::string("?")) << "\n";
  if (e.contains("shield_overrides") && e["shield_overrides"].is_object()) {
    out << "shield overrides by rule:";
    bool any = false;
    for (const auto& [rule, n] : e["shield_overrides"].items()) {
      if (n.is_number() && n.get<double>() > 0) {
        out << " " << rule << "=" << n.dump();
        any = true;
      }
    }
    out << (any ? "" : " none") << "\n";
  }
  out << "trajectory hash: " << e.value("trajectory_hash", std::string("?")) << "\n";
  if (j.contains("graph") && j["graph"].is_object()) {
    const nlohmann::ordered_json& g = j["graph"];
    const auto ms = [&](const char* key, const char* field) {
      return g.contains(key) && g[key].contains(field) ? g[key][field].get<double>() : 0.0;
    };
    std::string mode = g.value("time_mode", std::string("?"));
    if (g.contains("rate")) mode += " x" + g["rate"].dump();
    std::snprintf(line, sizeof line,
                  "graph: %s, %d steps in %.3f s wall; decision step p50 %.3f ms, p99 %.3f ms\n",
                  mode.c_str(), g.value("steps", 0), g.value("wall_s", 0.0),
                  ms("step_latency_ms", "p50"), ms("step_latency_ms", "p99"));
    out << line;
    out << "graph: configurations missing " << g.value("configs_missing", 0) << ", late "
        << g.value("configs_late", 0) << "; steps on the executive's safe mode "
        << g.value("safe_mode_steps", 0);
    if (g.contains("safe_mode_intervals") && !g["safe_mode_intervals"].empty())
      out << " (steps " << g["safe_mode_intervals"].dump() << ")";
    if (g.contains("missing_config_intervals") && !g["missing_config_intervals"].empty())
      out << "; configuration held on steps " << g["missing_config_intervals"].dump();
    out << "\n";
  }
  return out.str();
}

}  // namespace corvus::launch
