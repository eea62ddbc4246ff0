#include "io/yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <ios>
#include <stdexcept>
#include <vector>

namespace exmo {
namespace {

//! `text` with its control characters written as escapes (`\n`, `\t`, `\x1b`), so that a key or
//! value echoed from the input keeps the message on one line.
std::string escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += fmt::format("\\x{:02x}", byte);
    }
  }
  return out;
}

}  // namespace

YamlReader::YamlReader(std::filesystem::path file, YAML::Node root, Thrower thrower)
    : file_(std::move(file)), root_(std::move(root)), thrower_(std::move(thrower)) {}

YamlReader YamlReader::open(const std::filesystem::path& file, Thrower thrower) {
  if (std::error_code error; std::filesystem::is_directory(file, error)) {
    thrower(fmt::format("{}: is a folder, not a file", file.string()), ErrorKind::Syntax,
            ErrorContext::in_file(file.string()));
  }
  try {
    return YamlReader(file, YAML::LoadFile(file.string()), thrower);
  } catch (const YAML::BadFile&) {
    thrower(fmt::format("{}: cannot open the file", file.string()), ErrorKind::Syntax,
            ErrorContext::in_file(file.string()));
  } catch (const std::ios_base::failure&) {  // opened, but not readable (/proc/self/mem)
    thrower(fmt::format("{}: cannot read the file (an input/output error)", file.string()),
            ErrorKind::Syntax, ErrorContext::in_file(file.string()));
  } catch (const YAML::ParserException& error) {
    thrower(fmt::format("{}:{}: malformed YAML: {}", file.string(), error.mark.line + 1, error.msg),
            ErrorKind::Syntax, ErrorContext::in_file(file.string(), error.mark.line + 1));
  }
  throw std::logic_error("YamlReader thrower returned");
}

YamlReader YamlReader::parse(const std::string& text, const std::string& origin, Thrower thrower) {
  try {
    return YamlReader(origin, YAML::Load(text), thrower);
  } catch (const YAML::ParserException& error) {
    thrower(fmt::format("{}:{}: malformed YAML: {}", origin, error.mark.line + 1, error.msg),
            ErrorKind::Syntax, ErrorContext::in_file(origin, error.mark.line + 1));
  }
  throw std::logic_error("YamlReader thrower returned");
}

void YamlReader::fail(const YAML::Node& node, const std::string& key, const std::string& message,
                      ErrorKind kind) const {
  int line = 0;
  if (node.IsDefined() && node.Mark().line >= 0) line = node.Mark().line + 1;
  const std::string where = line > 0 ? fmt::format("{}:{}", file_.string(), line) : file_.string();
  // Keys and values are the input's, echoed: their control characters are escaped.
  thrower_(escaped(key.empty() ? fmt::format("{}: {}", where, message)
                               : fmt::format("{}: {}: {}", where, key, message)),
           kind, ErrorContext::in_file(file_.string(), line, key));
  throw std::logic_error("YamlReader thrower returned");
}

void YamlReader::expect_keys(const YAML::Node& node, const std::string& key,
                             std::initializer_list<const char*> required,
                             std::initializer_list<const char*> optional) const {
  if (!node.IsMap()) fail(node, key, "expected a map of keys", ErrorKind::Key);
  const auto known = [&](const std::string& candidate) {
    const auto matches = [&](const char* name) { return candidate == name; };
    return std::any_of(required.begin(), required.end(), matches) ||
           std::any_of(optional.begin(), optional.end(), matches);
  };
  const std::string prefix = key.empty() ? "" : key + ".";
  for (const auto& entry : node) {
    const std::string child = entry.first.Scalar();
    if (!known(child)) {
      std::vector<std::string_view> names;
      for (const auto& list : {required, optional})
        names.insert(names.end(), list.begin(), list.end());
      const std::string_view nearest = nearest_name(child, names);
      fail(entry.first, prefix + child,
           fmt::format("unknown key ({}expected one of: {})",
                       nearest.empty() ? "" : fmt::format("did you mean {}? ", nearest),
                       fmt::join(names, ", ")),
           ErrorKind::Key);
    }
  }
  for (const char* name : required) {
    if (!node[name]) fail(node, prefix + name, "missing required key", ErrorKind::Key);
  }
}

double YamlReader::quantity(const YAML::Node& node, const std::string& key,
                            Dimension dimension) const {
  if (!node.IsScalar()) fail(node, key, "expected " + describe(dimension));
  try {
    return parse_quantity(node.Scalar(), dimension);
  } catch (const std::invalid_argument& error) {
    fail(node, key, error.what());
  }
}

double YamlReader::positive(const YAML::Node& node, const std::string& key,
                            Dimension dimension) const {
  const double value = quantity(node, key, dimension);
  if (!(value > 0.0)) fail(node, key, fmt::format("must be positive, got {}", node.Scalar()));
  return value;
}

int YamlReader::positive_integer(const YAML::Node& node, const std::string& key) const {
  const double value = quantity(node, key, Dimension::Dimensionless);
  if (!(value >= 1.0 && value == static_cast<int>(value))) {
    fail(node, key, fmt::format("expected a positive integer, got {}", node.Scalar()));
  }
  return static_cast<int>(value);
}

std::string YamlReader::string(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "expected a string");
  // YAML's "\0" (or a raw NUL byte) would cut a file name short where the system reads it: the
  // machine "\0x" named the preset folder itself. No name or file name exmo reads holds one.
  if (const std::size_t nul = node.Scalar().find('\0'); nul != std::string::npos) {
    fail(node, key, fmt::format("the string holds a NUL byte (at character {})", nul));
  }
  return node.Scalar();
}

std::vector<double> YamlReader::list(const YAML::Node& node, const std::string& key,
                                     std::size_t count, Dimension dimension) const {
  if (!node.IsSequence() || node.size() != count) {
    fail(node, key,
         fmt::format("expected a list of {} values, each {}", count, describe(dimension)));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < count; ++i) {
    values.push_back(quantity(node[i], fmt::format("{}[{}]", key, i), dimension));
  }
  return values;
}

Eigen::Vector2d YamlReader::point(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence() || node.size() != 2) {
    fail(node, key, "expected a point [x, y] of two lengths");
  }
  return {quantity(node[0], key + "[0]", Dimension::Length),
          quantity(node[1], key + "[1]", Dimension::Length)};
}

YAML::Node YamlReader::find(const std::string& dotted_key) const {
  std::vector<YAML::Node> path{root_};
  std::size_t start = 0;
  while (start < dotted_key.size()) {
    const std::size_t end = std::min(dotted_key.find('.', start), dotted_key.size());
    const YAML::Node& parent = path.back();
    const YAML::Node child =
        parent.IsMap() ? parent[dotted_key.substr(start, end - start)] : YAML::Node();
    if (!child.IsDefined()) break;
    path.push_back(child);
    start = end + 1;
  }
  return path.back();
}

}  // namespace exmo
