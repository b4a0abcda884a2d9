// YamlReader: typed access to YAML nodes with file:line:key error messages.
#include "yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "pantilt/core/error.hpp"
#include "pantilt/io/number_format.hpp"

namespace pantilt::io {
namespace {

std::string dotted(const std::string& parent_name, const std::string& key) {
  return parent_name.empty() ? key : parent_name + "." + key;
}

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

/// Throws InputError for a key that appears twice in a map of `node` or below.
void check_unique_keys(const YAML::Node& node, const std::string& name, const std::string& source) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) check_unique_keys(node[i], name + "[" + std::to_string(i) + "]", source);
    return;
  }
  if (!node.IsMap()) return;
  std::vector<std::pair<std::string, int>> seen;
  for (const auto& pair : node) {
    const std::string key = pair.first.IsScalar() ? pair.first.Scalar() : "?";
    const int line = pair.first.Mark().line + 1;
    for (const auto& [other, other_line] : seen) {
      if (other == key) {
        throw InputError(source + ":" + std::to_string(line) + ": " + dotted(name, key) + ": appears twice (also on line " +
                         std::to_string(other_line) + ")");
      }
    }
    seen.emplace_back(key, line);
    check_unique_keys(pair.second, dotted(name, key), source);
  }
}

/// Refuses anchors (&name) and aliases (*name) as the parser meets them, before any node is
/// built: no pantilt format needs them, and nested aliases expand exponentially (nine levels in
/// 700 bytes would take hours to walk).
class NoAliases : public YAML::EventHandler {
 public:
  explicit NoAliases(const std::string& source) : source_(source) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { check(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { refuse(mark, "an alias (*name)"); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    check(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    check(mark, anchor);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    check(mark, anchor);
  }
  void OnMapEnd() override {}

 private:
  void check(const YAML::Mark& mark, YAML::anchor_t anchor) const {
    if (anchor != YAML::NullAnchor) refuse(mark, "an anchor (&name)");
  }
  [[noreturn]] void refuse(const YAML::Mark& mark, const char* what) const {
    throw InputError(source_ + ":" + std::to_string(mark.line + 1) + ": " + what +
                     ": pantilt's files hold plain values; write each one out instead of referring to another");
  }
  const std::string& source_;
};

}  // namespace

YAML::Node YamlReader::load(const std::string& text) const {
  try {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    NoAliases no_aliases(source_);
    parser.HandleNextDocument(no_aliases);
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) {
      throw InputError(source_ + ": not a YAML map of keys (is this the right file?)");
    }
    check_unique_keys(root, "", source_);
    return root;
  } catch (const YAML::ParserException& e) {
    throw InputError(source_ + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
}

void YamlReader::expect_format(const YAML::Node& root, const std::string& format) const {
  const std::string found = string(root, "", "format");
  if (found != format) {
    fail(root["format"], "format", "is '" + found + "'; this reader understands '" + format + "'");
  }
}

void YamlReader::fail(const YAML::Node& node, const std::string& key, const std::string& what) const {
  std::ostringstream message;
  message << source_;
  if (node.IsDefined() && node.Mark().line >= 0) message << ":" << node.Mark().line + 1;
  message << ": " << key << ": " << what;
  throw InputError(message.str());
}

YAML::Node YamlReader::child(const YAML::Node& parent, const std::string& parent_name,
                             const std::string& key) const {
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull()) {
    std::ostringstream message;
    message << source_;
    if (parent.Mark().line >= 0) message << ":" << parent.Mark().line + 1;
    message << ": " << (parent_name.empty() ? "" : parent_name + ": ") << "missing key '" << key << "'";
    throw InputError(message.str());
  }
  return node;
}

YAML::Node YamlReader::map(const YAML::Node& parent, const std::string& parent_name,
                           const std::string& key) const {
  const YAML::Node node = child(parent, parent_name, key);
  if (!node.IsMap()) fail(node, dotted(parent_name, key), "must be a map of keys, got " + describe(node));
  return node;
}

double YamlReader::to_number(const YAML::Node& node, const std::string& key) const {
  double value = 0.0;
  bool parsed = node.IsScalar();
  if (parsed) {
    try {
      value = node.as<double>();
    } catch (const YAML::BadConversion&) {
      parsed = false;
    }
  }
  if (!parsed) fail(node, key, "must be a number, got " + describe(node));
  if (!std::isfinite(value)) fail(node, key, "must be a finite number, got " + describe(node));
  return value;
}

double YamlReader::number(const YAML::Node& parent, const std::string& parent_name,
                          const std::string& key) const {
  return to_number(child(parent, parent_name, key), dotted(parent_name, key));
}

double YamlReader::positive_number(const YAML::Node& parent, const std::string& parent_name,
                                   const std::string& key) const {
  const double value = number(parent, parent_name, key);
  if (!(value > 0.0)) fail(parent[key], dotted(parent_name, key), "must be positive, got " + describe(parent[key]));
  return value;
}

double YamlReader::number_within(const YAML::Node& parent, const std::string& parent_name, const std::string& key,
                                 double low, double high, const std::string& why) const {
  const double value = number(parent, parent_name, key);
  if (!(value >= low && value <= high)) {
    // As a person writes numbers: -100000, 0.01, 1e+308 (shortest_decimal would give -1e+05).
    const auto text = [](double v) {
      std::ostringstream out;
      out << std::setprecision(15) << v;
      return out.str();
    };
    fail(parent[key], dotted(parent_name, key),
         "is " + text(value) + "; it must lie within " + text(low) + ".." + text(high) + " (" + why + ")");
  }
  return value;
}

int YamlReader::positive_integer(const YAML::Node& parent, const std::string& parent_name,
                                 const std::string& key, int most) const {
  const YAML::Node node = child(parent, parent_name, key);
  int value = 0;
  bool parsed = node.IsScalar();
  if (parsed) {
    try {
      value = node.as<int>();
    } catch (const YAML::BadConversion&) {
      parsed = false;
    }
  }
  if (!parsed || value <= 0) {
    fail(node, dotted(parent_name, key), "must be a positive whole number, got " + describe(node));
  }
  if (value > most) fail(node, dotted(parent_name, key), "is " + std::to_string(value) + "; at most " + std::to_string(most));
  return value;
}

std::string YamlReader::string(const YAML::Node& parent, const std::string& parent_name,
                               const std::string& key) const {
  const YAML::Node node = child(parent, parent_name, key);
  if (!node.IsScalar()) fail(node, dotted(parent_name, key), "must be text, got " + describe(node));
  return node.Scalar();
}

std::vector<double> YamlReader::numbers(const YAML::Node& parent, const std::string& parent_name,
                                        const std::string& key, std::size_t count) const {
  const YAML::Node node = child(parent, parent_name, key);
  const std::string name = dotted(parent_name, key);
  if (!node.IsSequence() || node.size() != count) {
    std::ostringstream what;
    what << "must be a list of " << count << " numbers, got " << describe(node);
    if (node.IsSequence()) what << " of " << node.size();
    fail(node, name, what.str());
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < count; ++i) {
    values.push_back(to_number(node[i], name + "[" + std::to_string(i) + "]"));
  }
  return values;
}

Eigen::Vector3d YamlReader::vector3(const YAML::Node& parent, const std::string& parent_name,
                                    const std::string& key) const {
  const std::vector<double> v = numbers(parent, parent_name, key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

PinholeCamera read_camera(const YamlReader& reader, const YAML::Node& root, const std::string& key,
                          bool distortion_optional) {
  const YAML::Node node = reader.map(root, "", key);
  PinholeCamera camera;
  camera.width = reader.positive_integer(node, key, "width", kImageSideMax_px);
  camera.height = reader.positive_integer(node, key, "height", kImageSideMax_px);
  camera.fx = reader.number(node, key, "fx");
  camera.fy = reader.number(node, key, "fy");
  camera.cx = reader.number(node, key, "cx");
  camera.cy = reader.number(node, key, "cy");
  if (!distortion_optional || node["distortion"]) {
    const std::vector<double> distortion = reader.numbers(node, key, "distortion", 5);
    std::copy(distortion.begin(), distortion.end(), camera.distortion.begin());
  }
  if (const std::optional<PinholeCamera::Problem> problem = camera.problem()) {
    reader.fail(node[problem->field], key + "." + problem->field, problem->what);
  }
  return camera;
}

void emit_camera(YAML::Emitter& out, const PinholeCamera& camera,
                 const std::vector<std::pair<std::string, double>>& extra, const std::string& source,
                 const std::vector<std::pair<std::string, std::vector<double>>>& sequences) {
  out << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << camera.width;
  out << YAML::Key << "height" << YAML::Value << camera.height;
  out << YAML::Key << "fx" << YAML::Value << shortest_decimal(camera.fx);
  out << YAML::Key << "fy" << YAML::Value << shortest_decimal(camera.fy);
  out << YAML::Key << "cx" << YAML::Value << shortest_decimal(camera.cx);
  out << YAML::Key << "cy" << YAML::Value << shortest_decimal(camera.cy);
  out << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const double k : camera.distortion) out << shortest_decimal(k);
  out << YAML::EndSeq;
  if (!source.empty()) out << YAML::Key << "source" << YAML::Value << source;
  for (const auto& [name, value] : extra) out << YAML::Key << name << YAML::Value << shortest_decimal(value);
  for (const auto& [name, values] : sequences) {
    out << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const double v : values) out << shortest_decimal(v);
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

std::string read_text_file(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw FileError(path.string() + ": " +
                    (std::filesystem::is_directory(status) ? "is a directory" : "is not a regular file (a device or a pipe)") +
                    ", not a file to read");
  }
  if (std::filesystem::exists(status) && std::filesystem::file_size(path, error) > max_bytes) {
    throw FileError(path.string() + ": " + std::to_string(std::filesystem::file_size(path, error)) + " bytes; a " +
                    (max_bytes == kYamlFileMaxBytes ? "calibration or rig file" : "dataset file") + " is at most " +
                    std::to_string(max_bytes) + " bytes (is this the right file?)");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw FileError(path.string() + ": cannot open for reading (does it exist?)");
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) throw FileError(path.string() + ": read error");
  return content.str();
}

}  // namespace pantilt::io
