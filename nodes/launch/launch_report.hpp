// What `corvus launch` tells at the end: one line per node, and the launch_report JSON written
// beside the mission summary (per node: runs, restarts, downtime intervals in wall seconds).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "nodes/launch/launch_file.hpp"
#include "nodes/launch/supervisor.hpp"

namespace corvus::launch {

/// "policy: 3 runs, 2 respawns, last: killed by SIGKILL, down 2.04 s", one per node.
std::vector<std::string> node_summary_lines(const LaunchOutcome& outcome);

/// The launch_report document (JSON text, ends with a newline).
std::string launch_report_json(const LaunchDescription& launch, const LaunchOutcome& outcome,
                               const std::string& started_at_utc);

/// "<dir>/<summary stem>.launch_report.json" for a summary "<dir>/<stem>.json".
std::string launch_report_path(const std::string& summary_path);

/// What identifies one version of a file: absent, or its inode and modification time.
struct FileStamp {
  bool exists = false;
  unsigned long long inode = 0;
  long long mtime_ns = 0;
  bool operator==(const FileStamp&) const = default;
};
FileStamp file_stamp(const std::string& path);

/// The file's text if it exists and differs from `before` (it was written since), else nullopt.
std::optional<std::string> read_file_if_changed(const std::string& path, const FileStamp& before);

/// The mission summary JSON (the sim's: `corvus eval`'s metrics for one episode plus its "graph"
/// object) as the table `corvus launch` prints. Throws std::runtime_error naming `source` if the
/// text is not such a summary.
std::string mission_summary_text(const std::string& summary_json, const std::string& source);

/// The current UTC time as "2025-01-31T12:00:00Z".
std::string utc_now_iso8601();

}  // namespace corvus::launch
