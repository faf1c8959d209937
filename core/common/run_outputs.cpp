#include "core/common/run_outputs.hpp"

#include <unistd.h>

#include <algorithm>

#include "core/common/atomic_file.hpp"
#include "core/common/error.hpp"

namespace dt {
namespace fs = std::filesystem;

namespace {
constexpr const char* kStagingPrefix = ".staging.";
}

RunOutputs::RunOutputs(fs::path run_dir)
    : run_dir_(std::move(run_dir)), staging_(run_dir_ / (kStagingPrefix + std::to_string(::getpid()))) {
  std::error_code ec;
  created_dir_ = !fs::exists(run_dir_, ec);
  if (fs::is_directory(run_dir_, ec))  // what killed commands staged there
    for (fs::directory_iterator it(run_dir_, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (name.rfind(kStagingPrefix, 0) == 0 && writer_is_gone(name.substr(std::string(kStagingPrefix).size())))
        fs::remove_all(it->path(), ec);
    }
}

RunOutputs::~RunOutputs() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (created_dir_ && fs::is_directory(run_dir_, ec) && fs::is_empty(run_dir_, ec)) fs::remove(run_dir_, ec);
}

std::string RunOutputs::stage(const std::string& name) {
  const fs::path relative(name);
  if (relative.is_absolute() || name.find("..") != std::string::npos) {  // pointed elsewhere: written there at once
    const fs::path there = run_dir_ / relative;
    if (there.has_parent_path()) fs::create_directories(there.parent_path());
    return there.string();
  }
  const fs::path staged = staging_ / name;
  fs::create_directories(staged.parent_path());
  if (std::find(staged_.begin(), staged_.end(), name) == staged_.end()) staged_.push_back(name);
  return staged.string();
}

void RunOutputs::write(const std::string& name, const std::string& content) { write_file_atomic(stage(name), content); }

std::string RunOutputs::path(const std::string& name) const {
  std::error_code ec;
  if (std::find(staged_.begin(), staged_.end(), name) != staged_.end() && fs::exists(staging_ / name, ec))
    return (staging_ / name).string();
  return (run_dir_ / name).string();
}

bool RunOutputs::exists(const std::string& name) const { return fs::exists(path(name)); }

void RunOutputs::commit() {
  for (const std::string& name : staged_) {
    const fs::path from = staging_ / name, to = run_dir_ / name;
    std::error_code ec;
    if (!fs::exists(from, ec)) continue;  // staged, then never written
    fs::create_directories(to.parent_path());
    fs::rename(from, to, ec);
    if (ec) throw Error(to.string() + ": could not move the staged output into place: " + ec.message());
  }
  staged_.clear();
  created_dir_ = false;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

}  // namespace dt
