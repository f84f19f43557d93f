// The strict YAML reader; see yaml_reader.hpp.
#include "world/io/yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace dock6d::world::io {
namespace {

std::string format_what(const std::string& file, int line, int column, const std::string& msg) {
  if (line <= 0) return fmt::format("{}: {}", file, msg);
  return fmt::format("{}:{}:{}: {}", file, line, column, msg);
}

std::string quoted(const std::string& name) { return "'" + name + "'"; }

// " 3 deg" for a value in a key with a unit, " 3" without.
std::string with_unit(double v, std::string_view unit) {
  if (unit.empty()) return fmt::format("{}", v);
  return fmt::format("{} {}", v, unit);
}

std::string describe_with_unit(const Range& r, std::string_view noun, std::string_view unit) {
  std::string s = r.describe(noun);
  if (!unit.empty() && (std::isfinite(r.min) || std::isfinite(r.max)))
    s += fmt::format(" ({})", unit);
  return s;
}

// What a node is, for "must be X, not Y" messages.
std::string kind_of(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "empty";
  if (n.IsSequence()) return fmt::format("a list of {}", n.size());
  if (n.IsMap()) return "a mapping";
  return fmt::format("'{}'", n.Scalar());
}

std::string count_text(Count c, std::string_view noun) {
  if (c.min == c.max) return fmt::format("a list of {} {}", c.min, noun);
  if (c.max == std::numeric_limits<std::size_t>::max()) {
    if (c.min <= 1)
      return c.min == 1 ? fmt::format("a non-empty list of {}", noun)
                        : fmt::format("a list of {}", noun);
    return fmt::format("a list of at least {} {}", c.min, noun);
  }
  return fmt::format("a list of {} to {} {}", c.min, c.max, noun);
}

// "[x, y, z]" for three entries, "[a, b, ...]" for a list of any length.
std::string example_list(Count c) {
  if (c.min == c.max && c.min == 2) return "[x, y]";
  if (c.min == c.max && c.min == 3) return "[x, y, z]";
  return "[a, b, ...]";
}

void check_count(const YAML::Node& n, const std::string& file, const std::string& name, Count c,
                 std::string_view noun) {
  if (!n.IsSequence())
    fail(file, n,
         fmt::format("{} must be {}, not {} (expected e.g. {}: {})", quoted(name),
                     count_text(c, noun), kind_of(n), name, example_list(c)));
  if (!c.contains(n.size()))
    fail(
        file, n,
        fmt::format("{} has {} values (expected {})", quoted(name), n.size(), count_text(c, noun)));
}

}  // namespace

// ---- errors and positions -------------------------------------------------

YamlError::YamlError(std::string file, int line, int column, std::string message)
    : std::runtime_error(format_what(file, line, column, message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      message_(std::move(message)) {}

std::string where(const std::string& file, const YAML::Mark& m) {
  if (m.is_null() || m.line < 0) return fmt::format("{}:1:1", file);
  return fmt::format("{}:{}:{}", file, m.line + 1, m.column + 1);
}

std::string where(const std::string& file, const YAML::Node& node) {
  return where(file, node.Mark());
}

void fail(const std::string& file, const YAML::Mark& m, const std::string& message) {
  if (m.is_null() || m.line < 0) throw YamlError(file, 1, 1, message);
  throw YamlError(file, m.line + 1, m.column + 1, message);
}

void fail(const std::string& file, const YAML::Node& at, const std::string& message) {
  fail(file, at.Mark(), message);
}

// ---- files ----------------------------------------------------------------

std::string read_text_file(const std::string& path, const std::string& kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw YamlError(
        path, 1, 1,
        fmt::format("cannot open the file: it does not exist (expected a readable {})", kind));
  // A special file (/dev/zero, a FIFO) would be read forever.
  if (!fs::is_regular_file(path, ec))
    throw YamlError(
        path, 1, 1,
        fmt::format("cannot open the file: not a regular file (expected a readable {})", kind));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw YamlError(path, 1, 1, fmt::format("cannot open the file (expected a readable {})", kind));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    fail(file, e.mark, fmt::format("YAML syntax error: {} (expected well-formed YAML)", e.msg));
  } catch (const YAML::Exception& e) {
    fail(file, e.mark, fmt::format("YAML error: {} (expected well-formed YAML)", e.msg));
  }
}

YAML::Node load_yaml_file(const std::string& path, const std::string& kind) {
  return parse_yaml(read_text_file(path, kind), path);
}

// ---- did you mean ---------------------------------------------------------

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::string closest_match(std::string_view word, const std::vector<std::string>& choices) {
  // Two edits are a typo even in a short word ("xyz" for "xyz_m"), but not
  // in one of two letters.
  const std::size_t limit = std::min(std::max<std::size_t>(2, word.size() / 3),
                                     std::max<std::size_t>(1, word.size() - 1));
  std::string best;
  std::size_t best_d = limit + 1;
  for (const auto& c : choices) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& choices) {
  const std::string m = closest_match(word, choices);
  return m.empty() ? "" : fmt::format("did you mean '{}'? ", m);
}

std::string did_you_mean_hint(std::string_view word, const std::vector<std::string>& choices) {
  const std::string m = closest_match(word, choices);
  return m.empty() ? "" : fmt::format("; did you mean '{}'?", m);
}

// ---- units and ranges -----------------------------------------------------

Unit unit_of(std::string_view key) {
  // Longest suffixes first, so that `_rad_s` is not read as `_s`.
  static constexpr Unit kUnits[] = {
      {"rad_s", "rad/s", 1.0}, {"deg_s", "deg/s", kRadPerDeg},
      {"m_s2", "m/s^2", 1.0},  {"nm_s", "N m s", 1.0},
      {"kgm2", "kg m^2", 1.0}, {"m_s", "m/s", 1.0},
      {"1_s", "1/s", 1.0},     {"deg", "deg", kRadPerDeg},
      {"rad", "rad", 1.0},     {"mm", "mm", 1e-3},
      {"px", "px", 1.0},       {"kg", "kg", 1.0},
      {"nm", "N m", 1.0},      {"hz", "Hz", 1.0},
      {"ms", "ms", 1e-3},      {"m", "m", 1.0},
      {"s", "s", 1.0},         {"n", "N", 1.0},
  };
  for (const Unit& u : kUnits) {
    if (key.size() > u.suffix.size() + 1 && key.ends_with(u.suffix) &&
        key[key.size() - u.suffix.size() - 1] == '_')
      return u;
  }
  return {};
}

bool Range::contains(double v) const {
  const bool lo = min_open ? v > min : v >= min;
  const bool hi = max_open ? v < max : v <= max;
  return lo && hi;
}

std::string Range::describe(std::string_view noun) const {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max)
    return fmt::format("a {} in {}{}, {}{}", noun, min_open ? "(" : "[", min, max,
                       max_open ? ")" : "]");
  if (has_min) {
    if (min == 0 && min_open) return fmt::format("a positive {}", noun);
    return fmt::format("a {} {} {}", noun, min_open ? ">" : ">=", min);
  }
  if (has_max) return fmt::format("a {} {} {}", noun, max_open ? "<" : "<=", max);
  return fmt::format("a {}", noun);
}

// ---- value reads ----------------------------------------------------------

double read_number(const YAML::Node& n, const std::string& file, const std::string& name,
                   const Range& range) {
  if (!n.IsScalar())
    fail(file, n,
         fmt::format("{} must be a number, not {} (expected e.g. {}: 1.5)", quoted(name),
                     kind_of(n), name));
  double v = 0;
  if (!YAML::convert<double>::decode(n, v))
    fail(file, n,
         fmt::format("{} is not a number: '{}' (expected a number)", quoted(name), n.Scalar()));
  if (!std::isfinite(v))
    fail(
        file, n,
        fmt::format("{} is not finite: '{}' (expected a finite number)", quoted(name), n.Scalar()));
  if (!range.contains(v)) {
    const std::string_view unit = unit_of(name).symbol;
    fail(file, n,
         fmt::format("{} is {} (expected {})", quoted(name), with_unit(v, unit),
                     describe_with_unit(range, "number", unit)));
  }
  return v;
}

long long read_integer(const YAML::Node& n, const std::string& file, const std::string& name,
                       const Range& range) {
  if (!n.IsScalar())
    fail(file, n,
         fmt::format("{} must be an integer, not {} (expected e.g. {}: 3)", quoted(name),
                     kind_of(n), name));
  long long v = 0;
  if (!YAML::convert<long long>::decode(n, v)) {
    // 3.0 is a whole number too.
    double d = 0;
    if (!YAML::convert<double>::decode(n, d) || !std::isfinite(d) || d != std::floor(d) ||
        std::fabs(d) > 9.0e15)
      fail(file, n,
           fmt::format("{} is not an integer: '{}' (expected a whole number)", quoted(name),
                       n.Scalar()));
    v = static_cast<long long>(d);
  }
  if (!range.contains(static_cast<double>(v))) {
    const std::string_view unit = unit_of(name).symbol;
    fail(file, n,
         fmt::format("{} is {} (expected {})", quoted(name),
                     unit.empty() ? fmt::format("{}", v) : fmt::format("{} {}", v, unit),
                     describe_with_unit(range, "integer", unit)));
  }
  return v;
}

std::uint64_t read_uint64(const YAML::Node& n, const std::string& file, const std::string& name) {
  std::uint64_t v = 0;
  if (!n.IsScalar() || n.Scalar().empty() || n.Scalar()[0] == '-' ||
      !YAML::convert<std::uint64_t>::decode(n, v))
    fail(file, n,
         fmt::format("{} must be a non-negative whole number, not {} (expected e.g. {}: 1)",
                     quoted(name), kind_of(n), name));
  return v;
}

bool read_bool(const YAML::Node& n, const std::string& file, const std::string& name) {
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
    fail(file, n,
         fmt::format("{} must be true or false, not {} (expected a boolean)", quoted(name),
                     kind_of(n)));
  return v;
}

std::string read_text(const YAML::Node& n, const std::string& file, const std::string& name,
                      Text text) {
  if (!n.IsScalar())
    fail(file, n,
         fmt::format("{} must be a string, not {} (expected e.g. {}: text)", quoted(name),
                     kind_of(n), name));
  if (text == Text::kNonEmpty && n.Scalar().empty())
    fail(file, n,
         fmt::format("{} is empty (expected a non-empty string, e.g. {}: text)", quoted(name),
                     name));
  return n.Scalar();
}

std::vector<double> read_numbers(const YAML::Node& n, const std::string& file,
                                 const std::string& name, Count count, const Range& each) {
  check_count(n, file, name, count, "numbers");
  std::vector<double> out;
  out.reserve(n.size());
  // Elements are named after the list so that their unit is the list's.
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(read_number(n[i], file, name, each));
  return out;
}

std::vector<std::string> read_texts(const YAML::Node& n, const std::string& file,
                                    const std::string& name, Count count, Text text) {
  check_count(n, file, name, count, "strings");
  std::vector<std::string> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(read_text(n[i], file, name, text));
  return out;
}

std::string one_of(const std::vector<std::string>& choices) {
  std::string out;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) out += i + 1 == choices.size() ? " or " : ", ";
    out += choices[i];
  }
  return out;
}

std::string read_choice(const YAML::Node& n, const std::string& file, const std::string& name,
                        const std::vector<std::string>& choices) {
  if (!n.IsScalar())
    fail(file, n,
         fmt::format("{} must be one of {}, not {} (expected e.g. {}: {})", quoted(name),
                     one_of(choices), kind_of(n), name, choices.empty() ? "" : choices.front()));
  const std::string v = n.Scalar();
  if (std::find(choices.begin(), choices.end(), v) == choices.end())
    fail(file, n,
         fmt::format("{} is '{}' (expected {}{})", quoted(name), v, one_of(choices),
                     did_you_mean_hint(v, choices)));
  return v;
}

double read_radians(const YAML::Node& n, const std::string& file, const std::string& name,
                    const Range& range) {
  const Unit u = unit_of(name);
  if (u.suffix != "deg" && u.suffix != "rad")
    throw std::logic_error("read_radians: '" + name + "' is not named in _deg or _rad");
  const double v = read_number(n, file, name, range);
  return u.suffix == "deg" ? v * kRadPerDeg : v;
}

// ---- MapReader ------------------------------------------------------------

MapReader::MapReader(const YAML::Node& node, std::string file, std::string path, std::string what)
    : node_(node), file_(std::move(file)), path_(std::move(path)), what_(std::move(what)) {
  if (what_.empty()) what_ = path_.empty() ? "the file" : path_;
  if (!node_.IsMap())
    fail(node_, fmt::format("{} must be a mapping, not {} (expected key: value pairs)", what_,
                            kind_of(node_)));
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar())
      fail(kv.first, fmt::format("a key in {} must be a plain name (expected name: value)", what_));
    if (!seen.insert(kv.first.Scalar()).second)
      fail(kv.first, fmt::format("duplicate key '{}' in {} (expected each key once)",
                                 kv.first.Scalar(), what_));
  }
}

std::string MapReader::key_name(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void MapReader::mark(const std::string& key) {
  if (known_set_.insert(key).second) known_.push_back(key);
}

bool MapReader::has(const std::string& key) const {
  const YAML::Node& map = node_;
  return static_cast<bool>(map[key]);
}

YAML::Node MapReader::node(const std::string& key) {
  mark(key);
  // Through a const node: a missing key gives an undefined node (false),
  // not a Null one, and nothing is inserted.
  const YAML::Node& map = node_;
  return map[key];
}

YAML::Node MapReader::required(const std::string& key) {
  YAML::Node n = node(key);
  if (!n) require({key});
  return n;
}

void MapReader::allow(const std::string& key) { mark(key); }

void MapReader::require(const std::vector<std::string>& keys) const {
  for (const auto& key : keys) {
    if (has(key)) continue;
    if (keys.size() == 1)
      fail(node_, fmt::format("missing key '{}' in {} (expected {}: ...)", key, what_, key));
    fail(node_, fmt::format("missing key '{}' in {} (expected keys: {})", key, what_,
                            fmt::join(keys, ", ")));
  }
}

void MapReader::fail(const YAML::Node& at, const std::string& message) const {
  io::fail(file_, at, message);
}

namespace {

// What MapReader's get()s share: false when `key` is absent, else
// read(node, the key's full name) and true.
template <class F>
bool read_if_present(MapReader& r, const std::string& key, F&& read) {
  const YAML::Node n = r.node(key);
  if (!n) return false;
  read(n, r.key_name(key));
  return true;
}

}  // namespace

bool MapReader::get(const std::string& key, double& out, const Range& range) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out = read_number(n, file_, name, range);
  });
}

bool MapReader::get(const std::string& key, int& out, const Range& range) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    Range r = range;
    r.min = std::max(r.min, static_cast<double>(std::numeric_limits<int>::min()));
    r.max = std::min(r.max, static_cast<double>(std::numeric_limits<int>::max()));
    out = static_cast<int>(read_integer(n, file_, name, r));
  });
}

bool MapReader::get(const std::string& key, std::uint64_t& out) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out = read_uint64(n, file_, name);
  });
}

bool MapReader::get(const std::string& key, bool& out) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out = read_bool(n, file_, name);
  });
}

bool MapReader::get(const std::string& key, std::string& out, Text text) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out = read_text(n, file_, name, text);
  });
}

bool MapReader::get(const std::string& key, std::string& out,
                    const std::vector<std::string>& choices) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out = read_choice(n, file_, name, choices);
  });
}

bool MapReader::get(const std::string& key, Eigen::Vector2d& out, const Range& each) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    const auto v = read_numbers(n, file_, name, Count::exactly(2), each);
    out = Eigen::Vector2d(v[0], v[1]);
  });
}

bool MapReader::get(const std::string& key, Eigen::Vector3d& out, const Range& each) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    const auto v = read_numbers(n, file_, name, Count::exactly(3), each);
    out = Eigen::Vector3d(v[0], v[1], v[2]);
  });
}

bool MapReader::get(const std::string& key, std::vector<double>& out, Count count,
                    const Range& each) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out = read_numbers(n, file_, name, count, each);
  });
}

bool MapReader::get(const std::string& key, std::vector<std::string>& out, Count count, Text text) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out = read_texts(n, file_, name, count, text);
  });
}

bool MapReader::get_radians(const std::string& key, double& out_rad, const Range& range) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    out_rad = read_radians(n, file_, name, range);
  });
}

bool MapReader::get_radians(const std::string& key, Eigen::Vector3d& out_rad, const Range& each) {
  return read_if_present(*this, key, [&](const YAML::Node& n, const std::string& name) {
    if (unit_of(name).suffix != "deg" && unit_of(name).suffix != "rad")
      throw std::logic_error("get_radians: '" + name + "' is not named in _deg or _rad");
    const auto v = read_numbers(n, file_, name, Count::exactly(3), each);
    const double k = unit_of(name).suffix == "deg" ? kRadPerDeg : 1.0;
    out_rad = Eigen::Vector3d(v[0], v[1], v[2]) * k;
  });
}

double MapReader::number(const std::string& key, const Range& range) {
  return read_number(required(key), file_, key_name(key), range);
}

long long MapReader::integer(const std::string& key, const Range& range) {
  return read_integer(required(key), file_, key_name(key), range);
}

bool MapReader::boolean(const std::string& key) {
  return read_bool(required(key), file_, key_name(key));
}

std::string MapReader::text(const std::string& key, Text text) {
  return read_text(required(key), file_, key_name(key), text);
}

std::string MapReader::choice(const std::string& key, const std::vector<std::string>& choices) {
  return read_choice(required(key), file_, key_name(key), choices);
}

std::vector<double> MapReader::numbers(const std::string& key, Count count, const Range& each) {
  return read_numbers(required(key), file_, key_name(key), count, each);
}

Eigen::Vector3d MapReader::vector3(const std::string& key, const Range& each) {
  const auto v = read_numbers(required(key), file_, key_name(key), Count::exactly(3), each);
  return {v[0], v[1], v[2]};
}

double MapReader::radians(const std::string& key, const Range& range) {
  return read_radians(required(key), file_, key_name(key), range);
}

std::vector<YamlError> MapReader::unknown_keys() const {
  std::vector<YamlError> out;
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    if (known_set_.count(key)) continue;
    const std::string message =
        fmt::format("unknown key '{}' in {} (expected one of: {}{})", key, what_,
                    fmt::join(known_, ", "), did_you_mean_hint(key, known_));
    const YAML::Mark m = kv.first.Mark();
    out.emplace_back(file_, m.is_null() ? 1 : m.line + 1, m.is_null() ? 1 : m.column + 1, message);
  }
  return out;
}

void MapReader::finish() const {
  const auto unknown = unknown_keys();
  if (!unknown.empty()) throw unknown.front();
}

// ---- ErrorList ------------------------------------------------------------

void ErrorList::add(const std::string& file, const YAML::Mark& at, const std::string& message) {
  attempt([&] { io::fail(file, at, message); });
}

void ErrorList::sort_by_position() {
  std::stable_sort(errors_.begin(), errors_.end(), [](const YamlError& a, const YamlError& b) {
    if (a.file() != b.file()) return a.file() < b.file();
    if (a.line() != b.line()) return a.line() < b.line();
    return a.column() < b.column();
  });
}

std::string ErrorList::text() const {
  std::string out;
  for (const auto& e : errors_) {
    if (!out.empty()) out += '\n';
    out += e.what();
  }
  return out;
}

}  // namespace dock6d::world::io
