// One command's outputs in a run directory, staged and committed together. Each file is written
// under <run_dir>/.staging.<pid>/ and moved into the run directory by commit(), at the end of the
// command; a command that throws or is killed before then leaves the run directory as it was (the
// next RunOutputs there removes a killed command's staging). Files that must survive a crash as
// they are written — checkpoints, train.csv, mining task files, a robot's cycle logs — are not
// staged: they have their own resume rules.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace dt {

class RunOutputs {
 public:
  explicit RunOutputs(std::filesystem::path run_dir);
  ~RunOutputs();  // without commit(): the staged files are removed, the run directory untouched
  RunOutputs(const RunOutputs&) = delete;
  RunOutputs& operator=(const RunOutputs&) = delete;

  const std::filesystem::path& dir() const { return run_dir_; }
  // Where to write `name` (a path relative to the run directory); creates its staging folder. A
  // name that leads out of the run directory (absolute, or with '..') is not staged: the path
  // it names is returned, to be written at once.
  std::string stage(const std::string& name);
  // Writes `content` as `name`.
  void write(const std::string& name, const std::string& content);
  // Where to read `name` as this command sees the run: the staged file if there is one, else the
  // run directory's (which may not exist).
  std::string path(const std::string& name) const;
  bool exists(const std::string& name) const;
  // Moves every staged file into the run directory (each rename atomic), in the order staged.
  void commit();

 private:
  std::filesystem::path run_dir_, staging_;
  std::vector<std::string> staged_;
  bool created_dir_ = false;  // the run directory did not exist before: removed again if left empty
};

}  // namespace dt
