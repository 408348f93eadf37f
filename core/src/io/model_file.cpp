// Model file (.hdm), format version 1:
//
//   offset 0   8 bytes   magic "HDTRACKM"
//   offset 8   uint32    format version, little-endian
//   offset 12  uint64    header length H in bytes, little-endian
//   offset 20  H bytes   JSON header (UTF-8): landmark set, view, nodes and
//                        their shapes, HMM states, training settings and
//                        sources, the payload's block list, length and checksum
//   offset 20+H          payload: little-endian IEEE-754 doubles, the blocks
//                        in header order, each matrix column-major
//
// Blocks, per node <name> (root, left_leg, ...) with D inputs, s dims, K components:
//   <name>.mean D x 1, <name>.basis D x s, <name>.eigenvalues D x 1 (all, descending),
//   <name>.weights K x 1, <name>.means s x K, <name>.covariances s x (s·K) (side by side);
// then hmm.transition K x K and hmm.initial K x 1 (K of the root).
// The file is exactly 20 + H + 8·(payload doubles) bytes; the payload's FNV-1a
// 64-bit hash is in the header. Doubles are stored bit for bit, so a loaded
// model computes exactly what the saved one did.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/hierarchical_model.h"

namespace hdtrack {
namespace {

using nlohmann::json;

constexpr char kMagic[8] = {'H', 'D', 'T', 'R', 'A', 'C', 'K', 'M'};
constexpr std::size_t kPrefixBytes = 20;
static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big);

std::uint64_t Fnv1a64(const unsigned char* data, std::size_t size) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ data[i]) * 0x100000001b3ull;
  return hash;
}

std::string Hex64(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

template <typename T>
void AppendLittleEndian(std::string& out, T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

template <typename T>
T ReadLittleEndian(const unsigned char* bytes) {
  unsigned char copy[sizeof(T)];
  std::memcpy(copy, bytes, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(copy, copy + sizeof(T));
  T value;
  std::memcpy(&value, copy, sizeof(T));
  return value;
}

// The payload's blocks, in file order, with their expected shapes.
struct Block {
  std::string name;
  Eigen::Index rows, cols;
};

struct NodeShape {
  std::string name;
  Eigen::Index input_dims, dims, components;
  long count = 0;  // training samples of the eigenspace (MK)
};

std::vector<Block> ExpectedBlocks(const std::vector<NodeShape>& nodes) {
  std::vector<Block> blocks;
  for (const NodeShape& n : nodes) {
    blocks.push_back({n.name + ".mean", n.input_dims, 1});
    blocks.push_back({n.name + ".basis", n.input_dims, n.dims});
    blocks.push_back({n.name + ".eigenvalues", n.input_dims, 1});
    blocks.push_back({n.name + ".weights", n.components, 1});
    blocks.push_back({n.name + ".means", n.dims, n.components});
    blocks.push_back({n.name + ".covariances", n.dims, n.dims * n.components});
  }
  const Eigen::Index states = nodes.front().components;
  blocks.push_back({"hmm.transition", states, states});
  blocks.push_back({"hmm.initial", states, 1});
  return blocks;
}

json OptionsJson(const ModelOptions& o) {
  return {{"root_energy", o.root_energy},       {"part_energy", o.part_energy},
          {"clusters", o.clusters},             {"em_iterations", o.em_iterations},
          {"em_tolerance", o.em_tolerance},     {"covariance_floor", o.covariance_floor},
          {"hmm_iterations", o.hmm_iterations}, {"hmm_tolerance", o.hmm_tolerance},
          {"seed", o.seed},                     {"dims", o.dims},
          {"view", std::string(ModelViewName(o.view))}};
}

void AppendMatrix(std::string& payload, const Eigen::MatrixXd& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) AppendLittleEndian(payload, m.data()[i]);
}

// ------------------------------------------------------------------ loading

class ModelReader {
 public:
  explicit ModelReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& what) const { throw Error(path_ + ": " + what); }

  HierarchicalModel Read() {
    ReadBytes();
    const json header = ParseHeader();
    return Build(header);
  }

 private:
  void ReadBytes() {
    std::error_code ec;
    if (!std::filesystem::exists(path_, ec)) Fail("no such model file");
    std::ifstream in(path_, std::ios::binary);
    if (!in) Fail("cannot open the model file for reading");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    bytes_ = buffer.str();
    if (bytes_.size() < sizeof kMagic)
      Fail("truncated or not an hdtrack model: " + std::to_string(bytes_.size()) +
           " bytes, expected at least the 8-byte magic \"HDTRACKM\"");
    if (std::memcmp(bytes_.data(), kMagic, sizeof kMagic) != 0) {
      std::string found;
      for (std::size_t i = 0; i < sizeof kMagic; ++i) {
        const unsigned char c = bytes_[i];
        found += (c >= 32 && c < 127) ? std::string(1, static_cast<char>(c)) : "\\x" + Hex64(c).substr(14);
      }
      Fail("not an hdtrack model file: expected magic \"HDTRACKM\", found \"" + found + "\"");
    }
    if (bytes_.size() < kPrefixBytes)
      Fail("truncated: " + std::to_string(bytes_.size()) + " bytes, expected at least " +
           std::to_string(kPrefixBytes) + " (magic, version, header length)");
    const auto* raw = reinterpret_cast<const unsigned char*>(bytes_.data());
    const std::uint32_t version = ReadLittleEndian<std::uint32_t>(raw + 8);
    if (version != static_cast<std::uint32_t>(kModelFormatVersion))
      Fail("model format version " + std::to_string(version) + " is not supported: this hdtrack reads version " +
           std::to_string(kModelFormatVersion) + (version > kModelFormatVersion ? " (the file is newer)" : ""));
    header_bytes_ = ReadLittleEndian<std::uint64_t>(raw + 12);
    if (header_bytes_ > bytes_.size() - kPrefixBytes)
      Fail("truncated: the header is " + std::to_string(header_bytes_) + " bytes but only " +
           std::to_string(bytes_.size() - kPrefixBytes) + " follow the 20-byte prefix");
  }

  json ParseHeader() const {
    try {
      return json::parse(bytes_.substr(kPrefixBytes, header_bytes_));
    } catch (const json::exception& e) {
      Fail(std::string("the JSON header is malformed: ") + e.what());
    }
  }

  template <typename T>
  T Field(const json& object, const std::string& key, const std::string& where) const {
    if (!object.is_object() || !object.contains(key)) Fail(where + ": missing \"" + key + "\"");
    try {
      return object.at(key).get<T>();
    } catch (const json::exception&) {
      Fail(where + ": \"" + key + "\" has the wrong type: " + object.at(key).dump());
    }
  }

  void CheckLandmarks(const json& header) const {
    const auto landmarks = Field<std::vector<std::string>>(header, "landmarks", "header");
    if (landmarks.size() != static_cast<std::size_t>(kNumJoints))
      Fail("landmark set has " + std::to_string(landmarks.size()) + " names, expected the " +
           std::to_string(kNumJoints) + " canonical landmarks");
    for (int j = 0; j < kNumJoints; ++j)
      if (landmarks[j] != JointName(j))
        Fail("landmark " + std::to_string(j) + " is \"" + landmarks[j] + "\", expected \"" +
             std::string(JointName(j)) + "\"");
  }

  ModelOptions ReadOptions(const json& t) const {
    ModelOptions o;
    const std::string where = "training settings";
    o.root_energy = Field<double>(t, "root_energy", where);
    o.part_energy = Field<double>(t, "part_energy", where);
    o.clusters = Field<int>(t, "clusters", where);
    o.em_iterations = Field<int>(t, "em_iterations", where);
    o.em_tolerance = Field<double>(t, "em_tolerance", where);
    o.covariance_floor = Field<double>(t, "covariance_floor", where);
    o.hmm_iterations = Field<int>(t, "hmm_iterations", where);
    o.hmm_tolerance = Field<double>(t, "hmm_tolerance", where);
    o.seed = Field<std::uint64_t>(t, "seed", where);
    o.dims = Field<int>(t, "dims", where);
    o.view = ParseViewOrFail(Field<std::string>(t, "view", where));
    return o;
  }

  ModelView ParseViewOrFail(const std::string& name) const {
    try {
      return ParseModelView(name);
    } catch (const Error& e) {
      Fail(e.what());
    }
  }

  // A declared block must have the name and shape the node shapes imply.
  void CheckBlockDeclaration(const Block& expected, const json& declared) const {
    const std::string where = "payload block " + expected.name;
    const auto name = Field<std::string>(declared, "name", where);
    const auto rows = Field<long long>(declared, "rows", where);
    const auto cols = Field<long long>(declared, "cols", where);
    if (name != expected.name) Fail("payload block \"" + name + "\" found where \"" + expected.name + "\" was expected");
    if (rows != expected.rows || cols != expected.cols)
      Fail(where + ": expected " + std::to_string(expected.rows) + "x" + std::to_string(expected.cols) +
           " from the node shapes, found " + std::to_string(rows) + "x" + std::to_string(cols));
  }

  // Reads the next block (declaration already checked) from `offset` on.
  Eigen::MatrixXd NextBlock(const Block& block, std::size_t& offset) const {
    Eigen::MatrixXd m(block.rows, block.cols);
    const auto* raw = reinterpret_cast<const unsigned char*>(bytes_.data());
    for (Eigen::Index i = 0; i < m.size(); ++i, offset += 8) {
      m.data()[i] = ReadLittleEndian<double>(raw + offset);
      if (!std::isfinite(m.data()[i]))
        Fail("payload block " + block.name + ": entry " + std::to_string(i) + " is not a finite number");
    }
    return m;
  }

  HierarchicalModel Build(const json& header) const {
    if (Field<std::string>(header, "format", "header") != "hdtrack model")
      Fail("header \"format\" is not \"hdtrack model\"");
    CheckLandmarks(header);
    const int dims = Field<int>(header, "dims", "header");
    const ModelView view = ParseViewOrFail(Field<std::string>(header, "view", "header"));
    if (dims != 2 && dims != 3) Fail("dims is " + std::to_string(dims) + ", expected 2 or 3");
    if ((dims == 3) != (view == ModelView::ThreeD))
      Fail("dims " + std::to_string(dims) + " does not match view \"" + std::string(ModelViewName(view)) + "\"");

    const json nodes_json = header.contains("nodes") ? header["nodes"] : json();
    if (!nodes_json.is_array() || nodes_json.size() != static_cast<std::size_t>(HierarchicalModel::kNodeCount))
      Fail("expected " + std::to_string(HierarchicalModel::kNodeCount) + " nodes, found " +
           (nodes_json.is_array() ? std::to_string(nodes_json.size()) : std::string("none")));
    std::vector<NodeShape> shapes;
    for (int i = 0; i < HierarchicalModel::kNodeCount; ++i) {
      const Part part = static_cast<Part>(i);
      const json& n = nodes_json[i];
      const std::string where = "node " + std::to_string(i);
      NodeShape s{Field<std::string>(n, "name", where), 0, 0, 0, 0};
      if (s.name != PartName(part))
        Fail(where + " is \"" + s.name + "\", expected \"" + std::string(PartName(part)) + "\"");
      std::vector<std::string> expected_joints;
      for (int j : PartJoints(part)) expected_joints.emplace_back(JointName(j));
      if (Field<std::vector<std::string>>(n, "joints", "node " + s.name) != expected_joints)
        Fail("node " + s.name + ": joints " + n["joints"].dump() + ", expected " + json(expected_joints).dump());
      s.input_dims = Field<long long>(n, "input_dims", "node " + s.name);
      s.dims = Field<long long>(n, "dims", "node " + s.name);
      s.components = Field<long long>(n, "components", "node " + s.name);
      s.count = Field<long>(n, "count", "node " + s.name);
      const Eigen::Index expected_input = static_cast<Eigen::Index>(expected_joints.size()) * dims;
      if (s.input_dims != expected_input)
        Fail("node " + s.name + ": input_dims " + std::to_string(s.input_dims) + ", expected " +
             std::to_string(expected_input) + " (" + std::to_string(expected_joints.size()) + " joints x " +
             std::to_string(dims) + ")");
      if (s.dims < 1 || s.dims > s.input_dims)
        Fail("node " + s.name + ": dims " + std::to_string(s.dims) + " outside 1.." + std::to_string(s.input_dims));
      if (s.components < 1 || s.components > 100000)
        Fail("node " + s.name + ": components " + std::to_string(s.components) + " outside 1..100000");
      shapes.push_back(s);
    }
    const long long states = Field<long long>(header.value("hmm", json::object()), "states", "hmm");
    if (states != shapes.front().components)
      Fail("hmm: " + std::to_string(states) + " states, expected the root's " +
           std::to_string(shapes.front().components) + " components");

    // Payload: declared blocks must be exactly the expected ones; length and checksum must match.
    const std::vector<Block> blocks = ExpectedBlocks(shapes);
    const json declared = header.value("blocks", json::array());
    if (!declared.is_array() || declared.size() != blocks.size())
      Fail("expected " + std::to_string(blocks.size()) + " payload blocks, the header lists " +
           std::to_string(declared.is_array() ? declared.size() : 0));
    for (std::size_t i = 0; i < blocks.size(); ++i) CheckBlockDeclaration(blocks[i], declared[i]);
    std::uint64_t expected_doubles = 0;
    for (const Block& b : blocks) expected_doubles += static_cast<std::uint64_t>(b.rows * b.cols);
    const auto payload_doubles = Field<std::uint64_t>(header, "payload_doubles", "header");
    if (payload_doubles != expected_doubles)
      Fail("header declares " + std::to_string(payload_doubles) + " payload doubles, the shapes need " +
           std::to_string(expected_doubles));
    const std::size_t payload_start = kPrefixBytes + header_bytes_;
    const std::uint64_t expected_bytes = payload_start + 8 * expected_doubles;
    if (bytes_.size() < expected_bytes)
      Fail("truncated: expected " + std::to_string(expected_bytes) + " bytes (" + std::to_string(expected_doubles) +
           " doubles after the header), found " + std::to_string(bytes_.size()));
    if (bytes_.size() > expected_bytes)
      Fail("expected " + std::to_string(expected_bytes) + " bytes, found " + std::to_string(bytes_.size()) +
           " (trailing data)");
    const std::string checksum = Hex64(
        Fnv1a64(reinterpret_cast<const unsigned char*>(bytes_.data()) + payload_start, 8 * expected_doubles));
    const auto declared_checksum = Field<std::string>(header, "payload_fnv1a64", "header");
    if (checksum != declared_checksum)
      Fail("payload checksum " + checksum + " does not match the header's " + declared_checksum +
           " (the file is corrupt)");

    std::size_t offset = payload_start;
    std::size_t block_index = 0;
    auto next = [&] { return NextBlock(blocks[block_index++], offset); };
    std::vector<ModelNode> nodes;
    for (int i = 0; i < HierarchicalModel::kNodeCount; ++i) {
      const NodeShape& s = shapes[i];
      Eigen::MatrixXd mean = next(), basis = next(), eigenvalues = next();
      Eigen::MatrixXd weights = next(), means = next(), stacked = next();
      std::vector<Eigen::MatrixXd> covariances;
      for (Eigen::Index k = 0; k < s.components; ++k) covariances.push_back(stacked.middleCols(k * s.dims, s.dims));
      const double weight_sum = weights.sum();
      if ((weights.array() < 0).any() || std::abs(weight_sum - 1) > 1e-6)
        Fail("node " + s.name + ": mixture weights must be non-negative and sum to 1, they sum to " +
             std::to_string(weight_sum));
      try {
        nodes.emplace_back(static_cast<Part>(i), dims,
                           Eigenspace(mean.col(0), basis, eigenvalues.col(0), s.count),
                           GaussianMixture(weights.col(0), means, covariances));
      } catch (const std::invalid_argument& e) {
        Fail("node " + s.name + ": " + e.what());
      }
    }
    Eigen::MatrixXd transition = next(), initial = next();
    for (Eigen::Index r = 0; r < transition.rows(); ++r)
      if ((transition.row(r).array() < 0).any() || std::abs(transition.row(r).sum() - 1) > 1e-6)
        Fail("hmm: transition row " + std::to_string(r) + " is not a probability distribution");
    if ((initial.array() < 0).any() || std::abs(initial.sum() - 1) > 1e-6)
      Fail("hmm: initial probabilities are not a probability distribution");

    ModelProvenance provenance;
    const json training = header.value("training", json::object());
    provenance.options = ReadOptions(training);
    const json sources = training.value("sources", json::array());
    const json import_settings = training.value("import", json::object());
    for (const json& source : sources)
      provenance.sources.push_back({Field<std::string>(source, "file", "training source"),
                                    Field<long>(source, "frames", "training source")});
    for (const auto& [key, value] : import_settings.items())
      provenance.import_settings[key] = value.is_string() ? value.get<std::string>() : value.dump();

    try {
      return HierarchicalModel(std::move(nodes), Hmm(transition, initial.col(0)), view, std::move(provenance));
    } catch (const std::invalid_argument& e) {
      Fail(e.what());
    }
  }

  std::string path_;
  std::string bytes_;
  std::uint64_t header_bytes_ = 0;
};

}  // namespace

void SaveModel(const HierarchicalModel& model, const std::string& path) {
  std::vector<NodeShape> shapes;
  json nodes = json::array();
  for (int i = 0; i < model.NodeCount(); ++i) {
    const ModelNode& n = model.Node(i);
    shapes.push_back({std::string(n.Name()), n.VectorSize(), n.Dims(), n.Mixture().Components(), n.Space().Count()});
    std::vector<std::string> joints;
    for (int j : n.Joints()) joints.emplace_back(JointName(j));
    nodes.push_back({{"name", std::string(n.Name())},
                     {"joints", joints},
                     {"input_dims", n.VectorSize()},
                     {"dims", n.Dims()},
                     {"energy_kept", n.Space().EnergyKept()},
                     {"count", n.Space().Count()},
                     {"components", n.Mixture().Components()}});
  }

  std::string payload;
  for (int i = 0; i < model.NodeCount(); ++i) {
    const ModelNode& n = model.Node(i);
    AppendMatrix(payload, n.Space().Mean());
    AppendMatrix(payload, n.Space().Basis());
    AppendMatrix(payload, n.Space().AllEigenvalues());
    AppendMatrix(payload, n.Mixture().Weights());
    AppendMatrix(payload, n.Mixture().Means());
    for (int k = 0; k < n.Mixture().Components(); ++k) AppendMatrix(payload, n.Mixture().Covariance(k));
  }
  AppendMatrix(payload, model.RootHmm().Transition());
  AppendMatrix(payload, model.RootHmm().Initial());

  json blocks = json::array();
  for (const Block& b : ExpectedBlocks(shapes)) blocks.push_back({{"name", b.name}, {"rows", b.rows}, {"cols", b.cols}});
  std::vector<std::string> landmarks;
  for (int j = 0; j < kNumJoints; ++j) landmarks.emplace_back(JointName(j));
  const ModelProvenance& p = model.Provenance();
  json training = OptionsJson(p.options);
  training["sources"] = json::array();
  for (const auto& s : p.sources) training["sources"].push_back({{"file", s.file}, {"frames", s.frames}});
  training["import"] = p.import_settings;

  const json header = {{"format", "hdtrack model"},
                       {"version", kModelFormatVersion},
                       {"landmarks", landmarks},
                       {"dims", model.CoordsPerJoint()},
                       {"view", std::string(ModelViewName(model.View()))},
                       {"nodes", nodes},
                       {"hmm", {{"states", model.RootHmm().States()}}},
                       {"training", training},
                       {"blocks", blocks},
                       {"payload_doubles", payload.size() / 8},
                       {"payload_fnv1a64", Hex64(Fnv1a64(reinterpret_cast<const unsigned char*>(payload.data()),
                                                         payload.size()))}};
  const std::string header_text = header.dump(1);

  std::string prefix(kMagic, sizeof kMagic);
  AppendLittleEndian<std::uint32_t>(prefix, kModelFormatVersion);
  AppendLittleEndian<std::uint64_t>(prefix, header_text.size());

  WriteFileAtomically(path, prefix + header_text + payload);
}

HierarchicalModel LoadModel(const std::string& path) { return ModelReader(path).Read(); }

}  // namespace hdtrack
