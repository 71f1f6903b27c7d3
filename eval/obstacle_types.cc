#include "eval/obstacle_types.h"

#include "core/atomic_file.h"
#include "core/error.h"

namespace org::eval {
namespace {

using nlohmann::json;

[[noreturn]] void Bad(const std::string& file, const std::string& field, const std::string& what) {
  throw FormatError(file, field, what);
}

// The array `key` of object `j` (at `where`).
const json& ArrayField(const json& j, const char* key, const std::string& file, const std::string& where) {
  const std::string field = where.empty() ? key : where + "." + key;
  if (!j.contains(key) || !j[key].is_array()) Bad(file, field, "expected an array");
  return j[key];
}

std::string StringField(const json& j, const char* key, const std::string& file, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string() || j[key].get<std::string>().empty()) {
    Bad(file, where + "." + key, "expected a non-empty string");
  }
  return j[key].get<std::string>();
}

}  // namespace

std::filesystem::path ObstacleTypes::PathFor(const std::filesystem::path& root, const std::string& split) {
  return root / ("sim_" + split + ".json");
}

std::optional<ObstacleTypes> ObstacleTypes::ReadForRoot(const std::filesystem::path& root, const std::string& split) {
  const std::filesystem::path path = PathFor(root, split);
  if (!std::filesystem::exists(path)) return std::nullopt;
  return Read(path);
}

ObstacleTypes ObstacleTypes::Read(const std::filesystem::path& path) {
  json doc;
  try {
    doc = json::parse(ReadTextFile(path));
  } catch (const json::parse_error& e) {
    throw FormatError(path.string(), 0, std::string("not valid JSON: ") + e.what());
  }
  return FromJson(doc, path.string());
}

ObstacleTypes ObstacleTypes::FromJson(const json& doc, const std::string& file) {
  if (!doc.is_object()) Bad(file, "(top level)", "expected a JSON object");
  ObstacleTypes types;
  const json& scenes = ArrayField(doc, "scenes", file, "");
  for (size_t s = 0; s < scenes.size(); ++s) {
    const std::string at_scene = "scenes[" + std::to_string(s) + "]";
    if (!scenes[s].is_object()) Bad(file, at_scene, "expected an object");
    const std::string scene = StringField(scenes[s], "name", file, at_scene);
    const json& sequences = ArrayField(scenes[s], "sequences", file, at_scene);
    for (size_t q = 0; q < sequences.size(); ++q) {
      const std::string at_seq = at_scene + ".sequences[" + std::to_string(q) + "]";
      if (!sequences[q].is_object()) Bad(file, at_seq, "expected an object");
      const std::string seq = StringField(sequences[q], "seq", file, at_seq);
      if (types.types_.count({scene, seq})) Bad(file, at_seq, "sequence " + scene + "/" + seq + " listed twice");
      LabelTypes& labels = types.types_[{scene, seq}];
      const json& obstacles = ArrayField(sequences[q], "obstacles", file, at_seq);
      for (size_t o = 0; o < obstacles.size(); ++o) {
        const std::string at = at_seq + ".obstacles[" + std::to_string(o) + "]";
        if (!obstacles[o].is_object()) Bad(file, at, "expected an object");
        const json& label = obstacles[o].contains("label") ? obstacles[o]["label"] : json();
        if (!label.is_number_integer() || label.get<int64_t>() < 2 || label.get<int64_t>() > 255) {
          Bad(file, at + ".label", "expected an integer label value in 2..255");
        }
        const int value = label.get<int>();
        if (labels.count(value)) Bad(file, at + ".label", "label " + std::to_string(value) + " listed twice");
        labels[value] = StringField(obstacles[o], "type", file, at);
      }
    }
  }
  return types;
}

LabelTypes ObstacleTypes::Of(const std::string& scene, const std::string& seq) const {
  const auto it = types_.find({scene, seq});
  return it == types_.end() ? LabelTypes() : it->second;
}

void ObstacleTypes::Set(const std::string& scene, const std::string& seq, int label, const std::string& type) {
  ORG_CHECK(label >= 2 && label <= 255) << "obstacle label values are 2..255, got " << label;
  types_[{scene, seq}][label] = type;
}

std::string TypeOfLabel(const LabelTypes& types, int label) {
  const auto it = types.find(label);
  return it == types.end() ? kUnknownObstacleType : it->second;
}

}  // namespace org::eval
