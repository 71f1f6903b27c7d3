#pragma once

// The obstacle type of each instance label of a rendered dataset, so that
// `org eval` can report ITPR per obstacle type (instance_breakdown.h).
//
// `org sim dataset` writes ROOT/sim_<split>.json (sim/dataset_generator.h):
//
//   {"scenes": [{"name": "71_Office_Marble",
//                "sequences": [{"seq": "001",
//                               "obstacles": [{"label": 2, "type": "wallet", ...}, ...]}, ...]}, ...]}
//
// where "label" is the pixel value (>= 2) of that obstacle in the sequence's
// label PNGs. Only these fields are read; anything else in the file is left
// alone. Real datasets have no such file: their obstacles have no type.

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace org::eval {

// Label value (>= 2) -> obstacle type ("wallet", "cable", ...) of one sequence.
using LabelTypes = std::map<int, std::string>;

// The type used for a label value no sequence entry names.
inline constexpr const char* kUnknownObstacleType = "unknown";

class ObstacleTypes {
 public:
  // ROOT/sim_<split>.json.
  static std::filesystem::path PathFor(const std::filesystem::path& root, const std::string& split);
  // The types of ROOT/sim_<split>.json; std::nullopt when the file does not
  // exist (a real dataset). Throws org::FormatError naming the file and the
  // field ("scenes[0].sequences[1].obstacles[2].label") of a malformed file.
  static std::optional<ObstacleTypes> ReadForRoot(const std::filesystem::path& root, const std::string& split);
  static ObstacleTypes Read(const std::filesystem::path& path);
  // The same from a parsed document; `file` names it in errors.
  static ObstacleTypes FromJson(const nlohmann::json& doc, const std::string& file);

  // The label types of one sequence; an empty map when the file does not list it.
  LabelTypes Of(const std::string& scene, const std::string& seq) const;
  void Set(const std::string& scene, const std::string& seq, int label, const std::string& type);
  size_t sequences() const { return types_.size(); }

 private:
  std::map<std::pair<std::string, std::string>, LabelTypes> types_;  // (scene, seq) -> its labels
};

// The type of `label` in `types`, kUnknownObstacleType when it is not there.
std::string TypeOfLabel(const LabelTypes& types, int label);

}  // namespace org::eval
