#include "core/yaml_fields.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace org {
namespace {

std::vector<std::string> SplitDotted(const std::string& dotted) {
  std::vector<std::string> parts;
  std::stringstream ss(dotted);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

}  // namespace

YamlFields YamlFields::Load(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  return Parse(text, path.string());
}

YamlFields YamlFields::Parse(const std::string& text, const std::string& name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw FormatError(name, 1, "expected a YAML mapping at the top level");
    return YamlFields(root, name);
  } catch (const YAML::Exception& e) {
    throw FormatError(name, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
}

YAML::Node YamlFields::Optional(const std::string& dotted) const {
  // Walk without creating keys (operator[] on a const node does not insert).
  YAML::Node walker = root_;
  for (const auto& part : SplitDotted(dotted)) {
    if (!walker.IsMap()) return YAML::Node();
    const YAML::Node child = static_cast<const YAML::Node&>(walker)[part];
    if (!child.IsDefined()) return YAML::Node();
    walker.reset(child);
  }
  return walker;
}

bool YamlFields::Has(const std::string& dotted) const {
  const YAML::Node n = Optional(dotted);
  return n.IsDefined() && !n.IsNull();
}

int YamlFields::LineOf(const std::string& dotted) const {
  // The line of the deepest existing node along the path.
  YAML::Node walker = root_;
  int line = walker.Mark().line + 1;
  for (const auto& part : SplitDotted(dotted)) {
    if (!walker.IsMap()) break;
    const YAML::Node child = static_cast<const YAML::Node&>(walker)[part];
    if (!child.IsDefined()) break;
    walker.reset(child);
    if (walker.Mark().line >= 0) line = walker.Mark().line + 1;
  }
  return line;
}

void YamlFields::Fail(const std::string& dotted, const std::string& what) const {
  throw FormatError(file_, LineOf(dotted), dotted, what);
}

YAML::Node YamlFields::Required(const std::string& dotted) const {
  YAML::Node n = Optional(dotted);
  if (!n.IsDefined() || n.IsNull()) Fail(dotted, "required key is missing");
  return n;
}

double YamlFields::ToDouble(const YAML::Node& node, const std::string& dotted) const {
  if (!node.IsScalar()) Fail(dotted, "expected a number");
  const std::string text = node.Scalar();
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) Fail(dotted, "expected a number, got '" + text + "'");
  if (!std::isfinite(value)) Fail(dotted, "expected a finite number, got '" + text + "'");
  return value;
}

std::vector<double> YamlFields::ToDoubles(const YAML::Node& node, const std::string& dotted,
                                          int expected_size) const {
  if (!node.IsSequence()) Fail(dotted, "expected a list of numbers");
  if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size) {
    Fail(dotted, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(node.size()));
  }
  std::vector<double> out;
  for (size_t i = 0; i < node.size(); ++i) {
    out.push_back(ToDouble(node[i], dotted + "[" + std::to_string(i) + "]"));
  }
  return out;
}

double YamlFields::RequiredDouble(const std::string& dotted) const { return ToDouble(Required(dotted), dotted); }

int YamlFields::RequiredInt(const std::string& dotted) const {
  const double v = RequiredDouble(dotted);
  if (v != std::floor(v) || std::abs(v) > 1e9) Fail(dotted, "expected an integer");
  return static_cast<int>(v);
}

std::string YamlFields::RequiredString(const std::string& dotted) const {
  const YAML::Node n = Required(dotted);
  if (!n.IsScalar()) Fail(dotted, "expected a string");
  return n.Scalar();
}

std::vector<double> YamlFields::RequiredDoubles(const std::string& dotted, int expected_size) const {
  return ToDoubles(Required(dotted), dotted, expected_size);
}

std::string FormatDouble(double value) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return std::string(buf, ptr);
}

YAML::Node DoubleNode(double value) { return YAML::Node(FormatDouble(value)); }

YAML::Node DoublesNode(const std::vector<double>& values) {
  YAML::Node node(YAML::NodeType::Sequence);
  for (double v : values) node.push_back(FormatDouble(v));
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

}  // namespace org
