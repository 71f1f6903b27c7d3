#pragma once

// Typed access to YAML documents with the error messages formats.md asks for:
// every failure names the file, the line and the dotted key, and what was
// expected ("calibration.yaml:7: key 'camera.fx': expected a positive number, got 'abc'").

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace org {

class YamlFields {
 public:
  // Parses `path`; a syntax error becomes a FormatError with its line.
  static YamlFields Load(const std::filesystem::path& path);
  // Parses text (for tests and embedded documents); `name` is used in errors.
  static YamlFields Parse(const std::string& text, const std::string& name);

  const YAML::Node& root() const { return root_; }
  YAML::Node& mutable_root() { return root_; }
  const std::string& file() const { return file_; }

  // `dotted` is the key path from the root ("camera.fx"). Required* throws
  // FormatError when the key is missing or of the wrong type.
  YAML::Node Required(const std::string& dotted) const;
  YAML::Node Optional(const std::string& dotted) const;  // null node if absent
  bool Has(const std::string& dotted) const;
  double RequiredDouble(const std::string& dotted) const;
  int RequiredInt(const std::string& dotted) const;
  std::string RequiredString(const std::string& dotted) const;
  std::vector<double> RequiredDoubles(const std::string& dotted, int expected_size = -1) const;

  // Throws FormatError at the node's line for key `dotted`.
  [[noreturn]] void Fail(const std::string& dotted, const std::string& what) const;

  // Converts a scalar node to double, failing with context (NaN/inf rejected).
  double ToDouble(const YAML::Node& node, const std::string& dotted) const;
  std::vector<double> ToDoubles(const YAML::Node& node, const std::string& dotted, int expected_size = -1) const;

 private:
  YamlFields(YAML::Node root, std::string file) : root_(std::move(root)), file_(std::move(file)) {}
  int LineOf(const std::string& dotted) const;

  YAML::Node root_;
  std::string file_;
};

// Nodes holding numbers as shortest round-trip text, so that written files
// read back bit-exact and stay readable (0.1, not 0.10000000000000001).
YAML::Node DoubleNode(double value);
// A flow-style list [a, b, c] of such numbers.
YAML::Node DoublesNode(const std::vector<double>& values);
// Full-precision, shortest round-trip text for a double ("0.1", "1415.310125").
std::string FormatDouble(double value);

}  // namespace org
