// Strict reading of exmo's YAML files: every error names the file, the line and the dotted key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "exmo/core/error.hpp"
#include "exmo/core/units.hpp"

namespace exmo {

class YamlReader {
 public:
  //! Called with the full message, its kind and where it lies; it throws the caller's own error
  //! type (an exmo::Error).
  using Thrower = std::function<void(const std::string&, ErrorKind, const ErrorContext&)>;

  //! Parses `file`; a missing file or malformed YAML is reported through `thrower`.
  static YamlReader open(const std::filesystem::path& file, Thrower thrower);
  //! Parses YAML (or JSON) text; `origin` stands for the file name in messages.
  static YamlReader parse(const std::string& text, const std::string& origin, Thrower thrower);

  const YAML::Node& root() const { return root_; }
  const std::filesystem::path& file() const { return file_; }

  //! `node` must be a map whose keys are all in `required` or `optional`, with every `required`.
  void expect_keys(const YAML::Node& node, const std::string& key,
                   std::initializer_list<const char*> required,
                   std::initializer_list<const char*> optional) const;

  double quantity(const YAML::Node& node, const std::string& key, Dimension dimension) const;
  double positive(const YAML::Node& node, const std::string& key, Dimension dimension) const;
  int positive_integer(const YAML::Node& node, const std::string& key) const;
  std::string string(const YAML::Node& node, const std::string& key) const;
  //! A sequence of exactly `count` quantities.
  std::vector<double> list(const YAML::Node& node, const std::string& key, std::size_t count,
                           Dimension dimension) const;
  //! A two-element sequence of lengths, [x, y].
  Eigen::Vector2d point(const YAML::Node& node, const std::string& key) const;

  //! The node at a dotted key, or the deepest existing ancestor (for a line number).
  YAML::Node find(const std::string& dotted_key) const;

  //! Reports `message` about `key`, at `node`'s line.
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& message,
                         ErrorKind kind = ErrorKind::Value) const;

 private:
  YamlReader(std::filesystem::path file, YAML::Node root, Thrower thrower);
  std::filesystem::path file_;
  YAML::Node root_;
  Thrower thrower_;
};

}  // namespace exmo
