// `corvus topic list | info | echo | hz`: inspection of a domain's topics, with output in the
// layout `ros2 topic` users know.
//
//   list [-t]      one user name per line (/sim/clock), -t appends " [corvus/msg/Clock]"
//   info T [-v]    Type / Publisher count / Subscription count; -v adds each endpoint's node,
//                  GID and QoS (reliability, history, durability, lifespan, deadline, liveliness)
//   echo T         each message as YAML-style lines, then "---"; --once, --field a.b, --csv
//   hz T           every second "average rate: X" and "\tmin: Ys max: Ys std dev: Ys window: N"
//
// Every function validates its arguments before touching DDS (ArgumentError, one line) and then
// runs on a participant of the DDS layer (the loopback profile) on the given domain.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "nodes/dds/tool_names.hpp"

namespace corvus::tools {

/// Polled (every 50 ms at most) by the long-running tools; true ends them cleanly.
using StopFn = std::function<bool()>;

struct DiscoveryOptions {
  std::optional<int> domain_id;  ///< else CORVUS_DOMAIN_ID, else 0
  /// list/info: how long to listen to discovery. A newcomer does not always get an answer to its
  /// own announcements: it may learn of a running participant only from that participant's
  /// periodic announcement (every 2 s in the loopback profile), so the default exceeds that.
  std::chrono::milliseconds spin_time{2500};
  std::string node_name{dds::tool_names::topic};  ///< the tool's participant name
};

struct ListOptions {
  DiscoveryOptions discovery;
  bool show_types = false;  ///< -t
};

struct InfoOptions {
  DiscoveryOptions discovery;
  std::string topic;
  bool verbose = false;  ///< -v
};

struct EchoOptions {
  DiscoveryOptions discovery;
  std::string topic;
  std::string field;               ///< --field a.b ("" = the whole message)
  bool csv = false;                ///< --csv
  std::uint64_t max_messages = 0;  ///< 0 = until stopped; --once = 1
  std::int32_t depth = 100;        ///< reader history
  std::ostream* log = nullptr;     ///< waiting notices (stderr in the CLI); may be null
};

struct HzOptions {
  DiscoveryOptions discovery;
  std::string topic;
  std::size_t window = 10000;                     ///< --window N: intervals kept
  std::chrono::milliseconds report_period{1000};  ///< one report per period
  std::ostream* log = nullptr;
};

/// Throw ArgumentError for bad arguments, ToolError / dds::DdsError for run-time failures.
/// list/info listen for spin_time, or until `stop()` (then report what was seen).
void topic_list(const ListOptions& options, std::ostream& out, const StopFn& stop = {});
void topic_info(const InfoOptions& options, std::ostream& out, const StopFn& stop = {});
/// Returns the number of messages printed.
std::uint64_t topic_echo(const EchoOptions& options, std::ostream& out, const StopFn& stop);
/// Returns the number of reports printed.
std::uint64_t topic_hz(const HzOptions& options, std::ostream& out, const StopFn& stop);

/// The statistics of one hz report, from reception times (ns, oldest first).
struct HzStats {
  double rate = 0;  ///< 1 / mean interval
  double min_s = 0;
  double max_s = 0;
  double std_dev_s = 0;
  std::size_t window = 0;  ///< messages in the window (intervals + 1), as ros2 reports it
};
HzStats hz_stats(const std::vector<std::int64_t>& times_ns);
/// The two report lines, each ending in '\n'.
std::string format_hz(const HzStats& stats);

}  // namespace corvus::tools
