// Model file (.hdm) reader. The payload checksum stops almost every mutation of
// the payload at the checksum test, so inputs whose first byte is odd have the
// rest of the input's header checksum recomputed over its payload first: then
// the shape, weight, covariance and HMM checks behind it are fuzzed too.
#include <cstring>
#include <nlohmann/json.hpp>

#include "fuzz_input.h"
#include "hdtrack/core/model/hierarchical_model.h"

namespace {

constexpr std::size_t kPrefixBytes = 20;  // magic, version, header length (core/src/io/model_file.cpp)

std::uint64_t Fnv1a64(const unsigned char* data, std::size_t size) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ data[i]) * 0x100000001b3ull;
  return hash;
}

// The file with the header's "payload_fnv1a64" matching its payload; unchanged
// when the header does not parse.
std::string WithPayloadChecksum(std::string bytes) {
  if (bytes.size() < kPrefixBytes) return bytes;
  std::uint64_t header_bytes = 0;
  std::memcpy(&header_bytes, bytes.data() + 12, 8);
  if (header_bytes > bytes.size() - kPrefixBytes) return bytes;
  nlohmann::json header = nlohmann::json::parse(bytes.substr(kPrefixBytes, header_bytes), nullptr, false);
  if (!header.is_object()) return bytes;
  const std::string payload = bytes.substr(kPrefixBytes + header_bytes);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(
                    Fnv1a64(reinterpret_cast<const unsigned char*>(payload.data()), payload.size())));
  header["payload_fnv1a64"] = hex;
  const std::string text = header.dump();
  const std::uint64_t length = text.size();
  std::string out = bytes.substr(0, 12);
  out.append(reinterpret_cast<const char*>(&length), 8);
  return out + text + payload;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hdtrack;
  if (size == 0) return 0;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 1) bytes = WithPayloadChecksum(std::move(bytes));
  const std::string& path = fuzz::WriteInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), ".hdm");
  fuzz::ExpectReadOrError(path, [&] {
    const HierarchicalModel model = LoadModel(path);
    Pose pose;
    model.PoseFromRoot(Eigen::VectorXd::Zero(model.Root().Dims()), pose);
  });
  return 0;
}
