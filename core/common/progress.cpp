#include "core/common/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace dt {

Progress::Progress(std::string label, long total, std::string unit, long first)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total > 0 ? total : 1), first_(first), tty_(isatty(2) != 0),
      start_(std::chrono::steady_clock::now()), last_print_(start_) {}

void Progress::update(long done) {
  const auto now = std::chrono::steady_clock::now();
  // A terminal is redrawn 10 times a second; a log gets a line per 10 %, and one a minute between
  // (a long run's log still shows it alive), at most every 2 s.
  const int decile = static_cast<int>(10 * done / total_);
  const auto since = now - last_print_;
  if (tty_ ? since < std::chrono::milliseconds(100)
           : since < std::chrono::seconds(2) || (decile == last_decile_ && since < std::chrono::minutes(1)))
    return;
  last_print_ = now;
  last_decile_ = decile;
  print(done, false);
}

void Progress::finish() { print(total_, true); }

void Progress::print(long done, bool final_line) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done - first_) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  const int width = 30;
  const int filled = static_cast<int>(width * done / total_);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "%s%s [%s] %3d%%  %ld/%ld %s  %.*f %s/s  ETA %.1fs%s%s%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), static_cast<int>(100 * done / total_), done, total_, unit_.c_str(), rate < 10 ? 2 : 0, rate,
               unit_.c_str(), eta, note_.empty() ? "" : "  ", note_.c_str(), (final_line || !tty_) ? "\n" : "\x1b[K");
  std::fflush(stderr);
}

}  // namespace dt
