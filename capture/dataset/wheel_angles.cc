#include "capture/dataset/wheel_angles.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/yaml_fields.h"

namespace org {

std::filesystem::path WheelAnglesPath(const SequencePaths& paths) {
  return paths.OdometryPath().parent_path() / (paths.id.scene + "_" + paths.id.seq + "_wheels.txt");
}

std::vector<WheelAngleRecord> ReadWheelAnglesFile(const std::filesystem::path& path, std::vector<int>* lines) {
  const std::string text = ReadTextFile(path);
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  std::vector<WheelAngleRecord> records;
  while (std::getline(in, line)) {
    ++line_number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    std::string token;
    while (fields >> token) tokens.push_back(token);
    if (tokens.size() != 4) {
      throw FormatError(path.string(), line_number,
                        "expected 4 columns (frame name, time, left and right wheel angle in rad), got " +
                            std::to_string(tokens.size()));
    }
    WheelAngleRecord r;
    r.frame_name = tokens[0];
    double* targets[3] = {&r.time, &r.left_rad, &r.right_rad};
    for (int i = 0; i < 3; ++i) {
      char* end = nullptr;
      const double v = std::strtod(tokens[i + 1].c_str(), &end);
      if (end == tokens[i + 1].c_str() || *end != '\0' || !std::isfinite(v)) {
        throw FormatError(path.string(), line_number,
                          "column " + std::to_string(i + 2) + ": expected a finite number, got '" + tokens[i + 1] + "'");
      }
      *targets[i] = v;
    }
    if (!records.empty() && r.time < records.back().time) {
      throw FormatError(path.string(), line_number, "time goes backwards");
    }
    records.push_back(r);
    if (lines) lines->push_back(line_number);
  }
  return records;
}

std::string WheelAnglesLine(const WheelAngleRecord& r) {
  return r.frame_name + " " + FormatDouble(r.time) + " " + FormatDouble(r.left_rad) + " " + FormatDouble(r.right_rad);
}

void WriteWheelAnglesFile(const std::filesystem::path& path, const std::vector<WheelAngleRecord>& records,
                          const std::string& comment) {
  std::string out = comment.empty() ? std::string() : "# " + comment + "\n";
  out += std::string(kWheelAnglesHeader) + "\n";
  for (const WheelAngleRecord& r : records) out += WheelAnglesLine(r) + "\n";
  WriteFileAtomic(path, out);
}

}  // namespace org
