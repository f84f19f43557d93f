// Strict reading of YAML mappings for the world file: every key is checked
// (an unknown key is a typo, not a silent default), every value's type is
// checked, and every error says `file:line:column: what (expected ...)`.
// Used by world_options.cpp and by callers that apply scenario overrides.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace dock6d::world::sim {

// Bad world, noise or placement data. what() is "file:line:column: ...";
// a command line tool maps it to exit code 2.
class WorldFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Formats "file:line:column: message" for a node (1-based line and column).
std::string where(const std::string& file, const YAML::Node& node);

// Reads one mapping. Call get_*() for each known key, then finish(), which
// throws on any key that was not asked for.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string file, std::string what);

  bool has(const std::string& key) const;
  YAML::Node node(const std::string& key);  // marks used; Null if absent
  const YAML::Node& self() const { return node_; }
  const std::string& file() const { return file_; }

  void get(const std::string& key, double& out, double min = -1e300, double max = 1e300);
  void get(const std::string& key, int& out, int min = -2147483647, int max = 2147483647);
  void get(const std::string& key, bool& out);
  void get(const std::string& key, std::string& out);
  void get(const std::string& key, std::uint64_t& out);
  void get(const std::string& key, Eigen::Vector3d& out);
  void get(const std::string& key, Eigen::Vector2d& out);
  void get(const std::string& key, std::vector<double>& out);
  void finish();

  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string what_;
  std::set<std::string> used_;
};

double as_double(const YAML::Node& n, const std::string& file, const std::string& key);

}  // namespace dock6d::world::sim
