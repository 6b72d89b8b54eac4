#include "nodes/corvus/progress.hpp"

#include "policy/ppo/trainer.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace corvus::cli {
namespace {

/// A rate with three significant figures or so, never in exponent form: 2.50, 12.3, 25344.
std::string rate_text(double rate) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, rate < 10.0 ? "%.2f" : rate < 100.0 ? "%.1f" : "%.0f", rate);
  return buffer;
}

}  // namespace

bool is_terminal(std::FILE* stream) {
  return stream != nullptr && ::isatty(::fileno(stream)) == 1;
}

int terminal_columns(std::FILE* stream) {
  winsize size{};
  if (!is_terminal(stream) || ::ioctl(::fileno(stream), TIOCGWINSZ, &size) != 0) return 0;
  return size.ws_col;
}

std::string eta_text(double seconds) {
  return policy::duration_text(seconds);
}

ProgressBar::ProgressBar(std::string label, long long total, std::string unit, std::FILE* out,
                         bool terminal, Clock::time_point start, long long done_before)
    : label_(std::move(label)),
      total_(std::max(total, 0LL)),
      unit_(std::move(unit)),
      out_(out),
      terminal_(terminal),
      start_(start),
      done_before_(done_before),
      last_write_(start),
      written_tenth_(tenth(done_before)) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && terminal_ && drawn_ && out_ != nullptr) {
    std::fputc('\n', out_);
    std::fflush(out_);
  }
}

long long ProgressBar::tenth(long long done) const {
  return total_ > 0 ? std::clamp(done, 0LL, total_) * 10 / total_ : 10;
}

std::string ProgressBar::line(long long done, std::string_view extra, Clock::time_point now) const {
  std::string text = label_ + ": ";
  if (terminal_) {
    const long long filled =
        total_ > 0 ? std::clamp(done, 0LL, total_) * bar_width / total_ : bar_width;
    text += '[';
    text.append(static_cast<std::size_t>(filled), '#');
    text.append(static_cast<std::size_t>(bar_width - filled), '.');
    text += "] ";
  }
  // The rate of this run's work, and the ETA at that rate.
  const double seconds = std::chrono::duration<double>(now - start_).count();
  const long long worked = done - done_before_;
  const bool measured = seconds > 0.0 && worked > 0;
  const double rate = measured ? static_cast<double>(worked) / seconds : 0.0;
  const double eta = done >= total_ ? 0.0
                     : measured     ? static_cast<double>(total_ - done) / rate
                                    : std::nan("");
  text += std::to_string(done) + "/" + std::to_string(total_) + " " + unit_ + ", ";
  text += (measured ? rate_text(rate) : std::string("-")) + " " + unit_ + "/s";
  text += ", ETA " + eta_text(eta);
  // Last, so that a line cut to a narrow terminal loses it first.
  if (!extra.empty()) {
    text += ", ";
    text += extra;
  }
  return text;
}

void ProgressBar::update(long long done, std::string_view extra, Clock::time_point now) {
  if (finished_ || out_ == nullptr || (!terminal_ && done == written_done_)) return;
  const bool at_total = done >= total_;
  const bool due =
      terminal_ ? !drawn_ || at_total || now - last_write_ >= redraw_interval
                : at_total || tenth(done) > written_tenth_ || now - last_write_ >= line_interval;
  if (!due) {
    pending_ = true;
    pending_done_ = done;
    pending_extra_.assign(extra);
    return;
  }
  if (terminal_) {
    draw(done, extra, now);
  } else {
    write_line(done, extra, now);
  }
}

void ProgressBar::finish(Clock::time_point now) {
  if (finished_ || out_ == nullptr) return;
  if (pending_) {
    if (terminal_) {
      draw(pending_done_, pending_extra_, now);
    } else {
      write_line(pending_done_, pending_extra_, now);
    }
  }
  if (terminal_ && drawn_) {
    std::fputc('\n', out_);
    std::fflush(out_);
  }
  finished_ = true;
}

void ProgressBar::draw(long long done, std::string_view extra, Clock::time_point now) {
  std::string text = line(done, extra, now);
  if (columns_ > 1 && text.size() >= static_cast<std::size_t>(columns_))
    text.resize(static_cast<std::size_t>(columns_ - 1));
  const std::size_t length = text.size();
  // Spaces over what is left of a longer previous line.
  if (length < drawn_length_) text.append(drawn_length_ - length, ' ');
  std::fputc('\r', out_);
  std::fputs(text.c_str(), out_);
  std::fflush(out_);
  drawn_ = true;
  drawn_length_ = length;
  last_write_ = now;
  pending_ = false;
}

void ProgressBar::write_line(long long done, std::string_view extra, Clock::time_point now) {
  std::fprintf(out_, "%s\n", line(done, extra, now).c_str());
  std::fflush(out_);
  written_done_ = done;
  written_tenth_ = tenth(done);
  last_write_ = now;
  pending_ = false;
}

}  // namespace corvus::cli
