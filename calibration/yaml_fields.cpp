// Strict YAML field reading for the calibration files, on world/io's
// reader (see yaml_fields.hpp).
#include "calibration/yaml_fields.hpp"

#include <fmt/format.h>

#include "calibration/calibration_error.hpp"
#include "world/io/rethrow_as.hpp"

namespace dock6d::calibration {
namespace io = world::io;

YAML::Node load_yaml_file(const std::string& path) {
  const YAML::Node doc = io::rethrow_as<DataError>([&] { return io::load_yaml_file(path); });
  if (!doc.IsMap()) throw DataError(path + ":1:1: not a YAML mapping (expected a mapping)");
  return doc;
}

std::string where(const std::string& file, const YAML::Node& node) {
  return io::where(file, node) + ": ";
}

void fail_at(const std::string& file, const YAML::Node& node, const std::string& message) {
  throw DataError(where(file, node) + message);
}

Fields::Fields(const YAML::Node& node, std::string file, std::string what)
    : file_(std::move(file)), what_(std::move(what)) {
  const bool nested = what_.find(".yaml") == std::string::npos && what_ != "calibration";
  io::rethrow_as<DataError>([&] {
    reader_.emplace(node, file_, nested ? what_ : std::string(), what_);
    return 0;
  });
}

bool Fields::has(const std::string& key) const { return reader_->has(key); }

YAML::Node Fields::required(const std::string& key) {
  return io::rethrow_as<DataError>([&] { return reader_->required(key); });
}

YAML::Node Fields::optional(const std::string& key) {
  return io::rethrow_as<DataError>([&] { return reader_->node(key); });
}

bool Fields::flag(const std::string& key, bool absent) {
  const YAML::Node n = optional(key);
  if (!n.IsDefined()) return absent;
  return io::rethrow_as<DataError>([&] { return io::read_bool(n, file_, key); });
}

double scalar_number(const YAML::Node& n, const std::string& file, const std::string& what) {
  return io::rethrow_as<DataError>([&] { return io::read_number(n, file, what); });
}

std::vector<double> number_list(const YAML::Node& n, const std::string& file,
                                const std::string& what, int count) {
  return io::rethrow_as<DataError>([&] {
    return io::read_numbers(n, file, what,
                            count < 0 ? io::Count{} : io::Count::exactly(std::size_t(count)));
  });
}

double Fields::number(const std::string& key, double min, double max) {
  return io::rethrow_as<DataError>([&] { return reader_->number(key, io::Range::in(min, max)); });
}

int Fields::integer(const std::string& key, int min, int max) {
  return io::rethrow_as<DataError>(
      [&] { return static_cast<int>(reader_->integer(key, io::Range::in(min, max))); });
}

std::string Fields::text(const std::string& key) {
  return io::rethrow_as<DataError>([&] { return reader_->text(key); });
}

std::vector<double> Fields::numbers(const std::string& key, int count) {
  return io::rethrow_as<DataError>([&] {
    return reader_->numbers(key, count < 0 ? io::Count{} : io::Count::exactly(std::size_t(count)));
  });
}

Eigen::Vector3d Fields::vector3(const std::string& key) {
  const std::vector<double> v = numbers(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

YAML::Node Fields::sequence(const std::string& key, bool non_empty) {
  const YAML::Node n = required(key);
  const std::string name = reader_->key_name(key);
  if (!n.IsSequence()) fail_at(file_, n, fmt::format("'{}' is not a list (expected a list)", name));
  if (non_empty && n.size() == 0)
    fail_at(file_, n, fmt::format("'{}' is empty (expected at least one entry)", name));
  return n;
}

void Fields::finish() const {
  io::rethrow_as<DataError>([&] {
    reader_->finish();
    return 0;
  });
}

}  // namespace dock6d::calibration
