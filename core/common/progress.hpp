// A progress line with rate and ETA on stderr: redrawn in place on a terminal; in a log a line
// every 10 % and once a minute between.
#pragma once

#include <chrono>
#include <string>

namespace dt {

class Progress {
 public:
  // `first`: where a resumed count starts; the rate and ETA count only what this run does.
  Progress(std::string label, long total, std::string unit, long first = 0);
  void update(long done);  // cheap when nothing is printed
  void note(std::string text) { note_ = std::move(text); }  // shown after the rate and ETA
  void finish();

 private:
  void print(long done, bool final_line);

  std::string label_, unit_, note_;
  long total_, first_;
  bool tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace dt
