// The progress line of `corvus train` and `corvus eval` (nodes/corvus/progress.hpp, issue 16): the
// exact text written to a FILE* (open_memstream) on a terminal (\r redraws, the bar, the throttle,
// a final newline) and off one (plain lines at each tenth, after 10 s, at the total), with the
// rate and ETA of an injected clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "nodes/corvus/progress.hpp"

namespace {

using corvus::cli::ProgressBar;
using std::chrono::milliseconds;
using std::chrono::seconds;

/// A FILE* writing to memory; text() is what was written so far.
class MemoryFile {
 public:
  MemoryFile() : file_(open_memstream(&buffer_, &size_)) {}
  ~MemoryFile() {
    std::fclose(file_);
    std::free(buffer_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  std::FILE* get() const { return file_; }
  std::string text() {
    std::fflush(file_);
    return std::string(buffer_, size_);
  }

 private:
  char* buffer_ = nullptr;
  std::size_t size_ = 0;
  std::FILE* file_;
};

const ProgressBar::Clock::time_point t0{};

long count(const std::string& s, char c) {
  return static_cast<long>(std::count(s.begin(), s.end(), c));
}

TEST(ProgressBar, BarFillsInProportionAtNoneAThirdAndAll) {
  MemoryFile out;
  const ProgressBar bar("eval", 3, "episodes", out.get(), true, t0);
  EXPECT_EQ(bar.line(0, {}, t0 + seconds(1)),
            "eval: [....................] 0/3 episodes, - episodes/s, ETA -");
  EXPECT_EQ(bar.line(1, {}, t0 + seconds(1)),
            "eval: [######..............] 1/3 episodes, 1.00 episodes/s, ETA 0:00:02");
  EXPECT_EQ(bar.line(3, {}, t0 + seconds(3)),
            "eval: [####################] 3/3 episodes, 1.00 episodes/s, ETA 0:00:00");
  EXPECT_EQ(out.text(), "");  // line() writes nothing
}

TEST(ProgressBar, TerminalRedrawsWithCarriageReturnsAndEndsWithNewline) {
  MemoryFile out;
  ProgressBar bar("eval", 3, "episodes", out.get(), true, t0);
  bar.update(0, {}, t0);
  bar.update(1, {}, t0 + seconds(1));
  bar.update(3, {}, t0 + seconds(3));
  bar.finish(t0 + seconds(3));
  const std::string first = "eval: [....................] 0/3 episodes, - episodes/s, ETA -";
  EXPECT_EQ(out.text(),
            "\r" + first +
                "\reval: [######..............] 1/3 episodes, 1.00 episodes/s, ETA 0:00:02"
                "\reval: [####################] 3/3 episodes, 1.00 episodes/s, ETA 0:00:00\n");
  bar.update(2, {}, t0 + seconds(9));  // after finish(): nothing
  bar.finish(t0 + seconds(9));
  EXPECT_EQ(count(out.text(), '\r'), 3);
  EXPECT_EQ(count(out.text(), '\n'), 1);
}

TEST(ProgressBar, TerminalClearsWhatALongerPreviousLineLeft) {
  MemoryFile out;
  ProgressBar bar("train", 10, "updates", out.get(), true, t0);
  bar.update(1, "mean return 123456.78", t0 + seconds(1));
  const std::string long_line = bar.line(1, "mean return 123456.78", t0 + seconds(1));
  bar.update(2, "mean return 1.00", t0 + seconds(2));
  const std::string short_line = bar.line(2, "mean return 1.00", t0 + seconds(2));
  ASSERT_LT(short_line.size(), long_line.size());
  EXPECT_EQ(out.text(), "\r" + long_line + "\r" + short_line +
                            std::string(long_line.size() - short_line.size(), ' '));
  EXPECT_EQ(short_line,
            "train: [####................] 2/10 updates, 1.00 updates/s, ETA 0:00:08, "
            "mean return 1.00");
}

TEST(ProgressBar, TerminalRedrawsAtMostTenTimesASecond) {
  MemoryFile out;
  ProgressBar bar("eval", 100, "episodes", out.get(), true, t0);
  bar.update(1, {}, t0 + milliseconds(100));
  bar.update(2, {}, t0 + milliseconds(110));  // 10 ms later: held back
  EXPECT_EQ(count(out.text(), '\r'), 1);
  EXPECT_EQ(out.text().find("2/100"), std::string::npos);
  bar.update(3, {}, t0 + milliseconds(200));  // 100 ms after the last redraw
  EXPECT_EQ(count(out.text(), '\r'), 2);
  bar.update(4, {}, t0 + milliseconds(250));
  bar.finish(t0 + milliseconds(260));  // draws what the throttle held back, then the newline
  const std::string text = out.text();
  EXPECT_EQ(count(text, '\r'), 3);
  EXPECT_NE(text.find("\reval: [....................] 4/100 episodes"), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(count(text, '\n'), 1);
}

TEST(ProgressBar, EtaFromTheRateOfThisRun) {
  MemoryFile out;
  ProgressBar bar("eval", 100, "episodes", out.get(), false, t0);
  bar.update(25, {}, t0 + seconds(10));
  EXPECT_EQ(out.text(), "eval: 25/100 episodes, 2.50 episodes/s, ETA 0:00:30\n");
  // A resumed run: the 10 updates done before the start are not in the rate.
  const ProgressBar resumed("train", 40, "updates", out.get(), false, t0, 10);
  EXPECT_EQ(resumed.line(20, "512 steps/s", t0 + seconds(10)),
            "train: 20/40 updates, 1.00 updates/s, ETA 0:00:20, 512 steps/s");
  EXPECT_EQ(corvus::cli::eta_text(3725.4), "1:02:05");
  EXPECT_EQ(corvus::cli::eta_text(std::nan("")), "-");
}

TEST(ProgressBar, PlainLinesAtEachTenthOnlyAndNoCarriageReturn) {
  MemoryFile out;
  {
    ProgressBar bar("eval", 100, "episodes", out.get(), false, t0);
    for (int done = 1; done <= 100; ++done) bar.update(done, {}, t0 + milliseconds(50 * done));
    bar.finish(t0 + seconds(5));
  }
  const std::string text = out.text();
  EXPECT_EQ(count(text, '\r'), 0);
  EXPECT_EQ(count(text, '\n'), 10);  // 10, 20, ..., 100: at most 11 and the last
  EXPECT_EQ(text.find('['), std::string::npos);
  EXPECT_EQ(text.substr(0, text.find('\n') + 1),
            "eval: 10/100 episodes, 20.0 episodes/s, ETA 0:00:05\n");
  EXPECT_NE(text.find("\neval: 100/100 episodes, 20.0 episodes/s, ETA 0:00:00\n"),
            std::string::npos);
}

TEST(ProgressBar, PlainLineAfterTenSecondsWithoutOneAndTheLastOnFinish) {
  MemoryFile out;
  ProgressBar bar("eval", 1000, "episodes", out.get(), false, t0);
  for (int done = 1; done <= 7; ++done) bar.update(done, {}, t0 + seconds(4 * done));
  // Lines at 12 s (3 done) and 24 s (6 done); 7 done at 28 s is held back until finish().
  EXPECT_EQ(out.text(),
            "eval: 3/1000 episodes, 0.25 episodes/s, ETA 1:06:28\n"
            "eval: 6/1000 episodes, 0.25 episodes/s, ETA 1:06:16\n");
  bar.finish(t0 + seconds(28));
  EXPECT_EQ(out.text().substr(out.text().rfind("eval:")),
            "eval: 7/1000 episodes, 0.25 episodes/s, ETA 1:06:12\n");
  EXPECT_EQ(count(out.text(), '\n'), 3);
}

TEST(ProgressBar, AnUnfinishedBarEndsItsLineWhenDestroyed) {
  MemoryFile out;
  { ProgressBar("eval", 10, "episodes", out.get(), true, t0).update(4, {}, t0 + seconds(1)); }
  EXPECT_EQ(out.text(),
            "\reval: [########............] 4/10 episodes, 4.00 episodes/s, "
            "ETA 0:00:02\n");
  MemoryFile plain;
  { ProgressBar("eval", 10, "episodes", plain.get(), false, t0).update(4, {}, t0); }
  EXPECT_EQ(plain.text(), "eval: 4/10 episodes, - episodes/s, ETA -\n");  // the 4th tenth
}

TEST(ProgressBar, TerminalLinesAreCutToTheWidth) {
  MemoryFile out;
  ProgressBar bar("eval", 10, "episodes", out.get(), true, t0);
  bar.set_columns(30);
  bar.update(5, {}, t0 + seconds(1));
  EXPECT_EQ(out.text(), "\reval: [##########..........] ");  // 29 characters
}

}  // namespace
