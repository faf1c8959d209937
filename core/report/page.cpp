#include "core/report/page.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"

namespace dt {
namespace fs = std::filesystem;
namespace {

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
}

}  // namespace

std::string bundled_script(const std::string& file, const char* env) {
  std::string path;
  if (const char* from_env = std::getenv(env)) {
    path = from_env;
  } else {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    path = (exe.parent_path() / ".." / "share" / "dextrack" / file).lexically_normal().string();
  }
  std::ifstream in(path);
  if (!in) throw Error(path + ": the bundled script is missing (built by the CMake target viewer_bundle)");
  std::stringstream s;
  s << in.rdbuf();
  std::string script = s.str();
  replace_all(script, "</script", "<\\/script");
  return script;
}

std::string inline_json(const nlohmann::json& data) {
  std::string json = data.dump();
  replace_all(json, "</", "<\\/");
  return json;
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  try {
    return nlohmann::json::parse(s.str());
  } catch (const nlohmann::json::exception& error) {
    throw InputError(path + ": not valid JSON (" + error.what() + ")");
  }
}

}  // namespace dt
