// The progress of a long `corvus train` or `corvus eval --episodes N` (issue 16): one line with a
// bar, the count, the rate and the ETA, redrawn in place on a terminal; plain lines at a bounded
// cadence when the output is a file or a pipe, so logs stay short and greppable.
//
//   terminal: \reval: [########............] 40/100 episodes, 12.3 episodes/s, ETA 0:00:05
//   plain:    eval: 40/100 episodes, 12.3 episodes/s, ETA 0:00:05
//
// The rate and the ETA are those of the work done since the bar started (this run: a resumed
// training's earlier updates are not counted), from steady_clock. Whether the output is a terminal
// is the caller's to say (is_terminal), so tests can force either; every time is a parameter for
// the same reason.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>

namespace corvus::cli {

/// isatty of the stream's descriptor.
bool is_terminal(std::FILE* stream);
/// The width of the terminal behind `stream` (TIOCGWINSZ), 0 when unknown or not a terminal.
int terminal_columns(std::FILE* stream);
/// h:mm:ss of a duration rounded to the second; "-" for a negative or non-finite one.
std::string eta_text(double seconds);

class ProgressBar {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr int bar_width = 20;  ///< characters between the brackets
  /// A terminal line is redrawn at most this often (about 10 times a second)...
  static constexpr Clock::duration redraw_interval = std::chrono::milliseconds(100);
  /// ...and a plain line is written at each tenth of the total, or after this long without one.
  static constexpr Clock::duration line_interval = std::chrono::seconds(10);

  /// `total` units (plural, e.g. "episodes") to do, `done_before` of them already done at
  /// `start` (not counted in the rate). A terminal gets the redrawn bar, anything else plain lines.
  ProgressBar(std::string label, long long total, std::string unit, std::FILE* out, bool terminal,
              Clock::time_point start = Clock::now(), long long done_before = 0);
  /// Ends a bar's line if finish() was not called (an exception unwinding past the bar).
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Cuts terminal lines to `columns` - 1 characters (so they never wrap); 0: no limit.
  void set_columns(int columns) { columns_ = columns; }

  /// `done` of the total are done; `extra` (e.g. "25344 steps/s") ends the line. Redraws the
  /// bar (throttled to redraw_interval), or writes a plain line at the cadence above and always at
  /// the total.
  void update(long long done, std::string_view extra = {}, Clock::time_point now = Clock::now());
  /// Draws what the throttle held back (a terminal) or the last state if its line was not written
  /// (plain), then ends the line. Once; update() after it writes nothing.
  void finish(Clock::time_point now = Clock::now());

  /// The text of the line for `done` at `now`, without \r, padding or newline (the bar only on a
  /// terminal).
  std::string line(long long done, std::string_view extra, Clock::time_point now) const;

 private:
  void draw(long long done, std::string_view extra, Clock::time_point now);
  void write_line(long long done, std::string_view extra, Clock::time_point now);
  long long tenth(long long done) const;

  std::string label_;
  long long total_;
  std::string unit_;
  std::FILE* out_;
  bool terminal_;
  Clock::time_point start_;
  long long done_before_;
  int columns_ = 0;
  // What was written last: a drawn bar's length (to clear it), its time; a plain line's count,
  // tenth and time.
  bool drawn_ = false;
  std::size_t drawn_length_ = 0;
  Clock::time_point last_write_;
  long long written_done_ = -1;
  long long written_tenth_ = 0;
  // The last update() not written yet (the throttle or the cadence held it back).
  bool pending_ = false;
  long long pending_done_ = 0;
  std::string pending_extra_;
  bool finished_ = false;
};

}  // namespace corvus::cli
