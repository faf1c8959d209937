#include "core/data/checkpoint.hpp"

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/common/atomic_file.hpp"
#include "core/common/error.hpp"

namespace dt {
namespace {

const std::string kMagic = "DEXTRACK-CHECKPOINT 1\n";

uint64_t fnv1a(const char* p, std::size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(p[i])) * 1099511628211ull;
  return h;
}

void put_u64(std::string& out, uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof(v)); }

}  // namespace

void write_checkpoint_bytes(const std::string& path, const nlohmann::json& meta, const std::string& bytes) {
  const std::string json = meta.dump();
  std::string out = kMagic;
  put_u64(out, json.size());
  out += json;
  put_u64(out, bytes.size());
  out += bytes;
  put_u64(out, fnv1a(out.data(), out.size()));
  write_file_atomic(path, out);
}

nlohmann::json read_checkpoint(const std::string& path, std::string* learner_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("checkpoint " + path + ": cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string data = buffer.str();
  auto fail = [&](const std::string& what) { return InputError("checkpoint " + path + ": " + what); };
  if (data.compare(0, kMagic.size(), kMagic) != 0) throw fail("not a dextrack checkpoint (no header)");
  std::size_t at = kMagic.size();
  auto read_u64 = [&](const char* what) {
    if (data.size() - at < 8) throw fail(std::string("truncated (ends before the ") + what + ")");
    uint64_t v;
    std::memcpy(&v, data.data() + at, 8);
    at += 8;
    return v;
  };
  const uint64_t json_size = read_u64("metadata length");
  // Sizes are compared with what is left, never added to a position: a forged size cannot wrap.
  if (json_size > data.size() - at) throw fail("truncated (ends inside the metadata)");
  const std::string json = data.substr(at, json_size);
  at += json_size;
  const uint64_t bytes_size = read_u64("learner state length");
  if (bytes_size > data.size() - at || data.size() - at - bytes_size < 8)
    throw fail("truncated: " + std::to_string(data.size()) + " bytes, the header announces " +
               (bytes_size > data.size() ? std::string("a learner state of ") + std::to_string(bytes_size) + " bytes"
                                         : std::to_string(at + bytes_size + 8)));
  const std::size_t bytes_at = at;
  at += bytes_size;
  const uint64_t stored = read_u64("checksum");
  if (at != data.size()) throw fail(std::to_string(data.size() - at) + " unexpected bytes after the checksum");
  if (stored != fnv1a(data.data(), data.size() - 8)) throw fail("checksum mismatch: the file is corrupt");
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(json);
  } catch (const std::exception& e) {
    throw fail(std::string("unreadable metadata: ") + e.what());
  }
  for (const char* key : {"seed", "options"})
    if (!meta.contains(key)) throw fail(std::string("metadata lacks '") + key + "'");
  if (learner_bytes) *learner_bytes = data.substr(bytes_at, bytes_size);
  return meta;
}

}  // namespace dt
