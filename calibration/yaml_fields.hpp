// Strict reading of the calibration YAML files (dataset and calibration
// files): every key is checked, unknown keys are errors, every error is a
// DataError "file:line:column: what is wrong, expected ...".
//
// A thin layer over the project's one strict reader (world/io/yaml_reader):
// the same checks and messages, its YamlError rethrown as DataError.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "world/io/yaml_reader.hpp"

namespace dock6d::calibration {

// The document of a YAML file; a missing or unreadable file or a syntax
// error is a DataError at the file (1:1) or at the parser's mark.
YAML::Node load_yaml_file(const std::string& path);

// "file:line:column: " for a node (1-based).
std::string where(const std::string& file, const YAML::Node& node);
[[noreturn]] void fail_at(const std::string& file, const YAML::Node& node,
                          const std::string& message);

// One mapping: ask for each known key, then finish() rejects the others.
class Fields {
 public:
  // Fails unless `node` is a mapping; `what` names it in errors: a file
  // ("camera.yaml") or, for a nested mapping, its path ("tags[2]"), which
  // then prefixes its keys.
  Fields(const YAML::Node& node, std::string file, std::string what);
  // The top-level mapping of the file at `path` (load_yaml_file).
  static Fields of_file(const std::string& path, std::string what) {
    return Fields(load_yaml_file(path), path, std::move(what));
  }

  bool has(const std::string& key) const;
  // The value of a required key (fails if absent); marks it used.
  YAML::Node required(const std::string& key);
  // The value of an optional key (undefined if absent); marks it known.
  YAML::Node optional(const std::string& key);
  double number(const std::string& key, double min = -1e300, double max = 1e300);
  int integer(const std::string& key, int min = -2147483647, int max = 2147483647);
  std::string text(const std::string& key);
  // An optional true/false key (`absent` when it is not there).
  bool flag(const std::string& key, bool absent);
  // A flow or block sequence of exactly `count` numbers (any count if < 0).
  std::vector<double> numbers(const std::string& key, int count);
  // A sequence of exactly 3 numbers.
  Eigen::Vector3d vector3(const std::string& key);
  // A required sequence (of anything); fails if empty when non_empty.
  YAML::Node sequence(const std::string& key, bool non_empty = true);
  void finish() const;

  const std::string& file() const { return file_; }
  const YAML::Node& node() const { return reader_->self(); }

 private:
  std::string file_;
  std::string what_;
  std::optional<world::io::MapReader> reader_;
};

// The number in a scalar node, or a DataError naming `what`.
double scalar_number(const YAML::Node& n, const std::string& file, const std::string& what);
std::vector<double> number_list(const YAML::Node& n, const std::string& file,
                                const std::string& what, int count);

}  // namespace dock6d::calibration
