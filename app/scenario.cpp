// Scenario file loading and checking; see scenario.hpp for the schema.
#include "app/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <set>

#include "world/io/rethrow_as.hpp"
#include "world/io/yaml_reader.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {
namespace {

constexpr double kPi = 3.14159265358979323846;

using world::io::Count;
using world::io::ErrorList;
using world::io::MapReader;
using world::io::Range;
using world::io::Text;
using world::io::YamlError;

// The key node of `key` in mapping m (for errors about the key itself).
YAML::Node key_node(const YAML::Node& m, const std::string& key) {
  for (const auto& kv : m)
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.first;
  return m;
}

void read_target(const YAML::Node& v, const std::string& file, ErrorList& errors,
                 TargetPlacement* t) {
  if (!v.IsMap())
    world::io::fail(
        file, v,
        "'target' must be a mapping (expected {position_m: [x, y, z], rpy_deg: [r, p, y]})");
  MapReader r(v, file, "target");
  errors.attempt([&] { r.get("position_m", t->position_m); });
  errors.attempt([&] { r.get("rpy_deg", t->rpy_deg); });
  for (const auto& e : r.unknown_keys()) errors.add(e);
}

void read_jitter(const YAML::Node& v, const std::string& file, ErrorList& errors,
                 PlacementJitter* j) {
  if (!v.IsMap())
    world::io::fail(file, v,
                    "'jitter' must be a mapping (expected e.g. {position_m: 0.008, yaw_deg: 4, "
                    "rig_start_deg: 1.5})");
  MapReader r(v, file, "jitter");
  // Upper bounds keep a draw a variation of the row, not another row.
  errors.attempt([&] { r.get("position_m", j->position_m, Range::in(0, 0.1)); });
  errors.attempt([&] { r.get("yaw_deg", j->yaw_deg, Range::in(0, 90)); });
  errors.attempt([&] { r.get("rig_start_deg", j->rig_start_deg, Range::in(0, 90)); });
  for (const auto& e : r.unknown_keys()) errors.add(e);
}

void read_noise(const YAML::Node& n, const std::string& file, ErrorList& errors, NoiseSpec* out) {
  if (n.IsScalar()) {
    out->profile = n.Scalar();
    out->terms.clear();
    if (out->profile.empty())
      world::io::fail(file, n, "'noise' is empty (expected ideal, hardware_like or a mapping)");
    return;
  }
  if (!n.IsMap())
    world::io::fail(file, n,
                    "'noise' must be a profile name or a mapping (expected ideal, hardware_like or "
                    "{profile: hardware_like, <term>: <number>})");
  MapReader r(n, file, "noise");
  r.allow("profile");
  r.allow("base");  // as the world file says it
  const std::vector<std::string>& terms = world::sim::noise_term_names();
  for (const auto& t : terms) r.allow(t);
  out->terms.clear();
  out->profile = "ideal";
  // In file order: of `profile` and `base`, the later one counts.
  for (const auto& kv : n) {
    const std::string key = kv.first.Scalar();
    if (key == "profile" || key == "base") {
      errors.attempt([&] {
        out->profile = world::io::read_text(kv.second, file, "noise.profile", Text::kNonEmpty);
      });
    } else if (std::find(terms.begin(), terms.end(), key) != terms.end()) {
      errors.attempt(
          [&] { out->terms[key] = world::io::read_number(kv.second, file, "noise." + key); });
    }
  }
  for (const auto& e : r.unknown_keys()) errors.add(e);
}

// Reads one scenario mapping (or the defaults mapping) onto `s`; every
// problem goes to `errors`.
void read_fields(const YAML::Node& m, const std::string& file, ErrorList& errors, Scenario* s,
                 bool is_defaults) {
  std::optional<MapReader> reader;
  if (!errors.attempt(
          [&] { reader.emplace(m, file, "", is_defaults ? "defaults" : "a scenario"); }))
    return;
  MapReader& r = *reader;
  const auto read = [&](auto&& f) { errors.attempt(f); };
  if (is_defaults) {
    r.allow("name");
    if (r.has("name"))
      errors.add(file, key_node(m, "name").Mark(),
                 "'name' cannot be a default (expected it in each scenario)");
  } else {
    read([&] { r.get("name", s->name, Text::kNonEmpty); });
  }
  read([&] { r.get("category", s->category, Text::kNonEmpty); });
  read([&] { r.get("setting", s->setting, Text::kNonEmpty); });
  read([&] {
    if (const YAML::Node v = r.node("target")) read_target(v, file, errors, &s->target);
  });
  read([&] { r.get("on_wedge", s->on_wedge); });
  read([&] { r.get("wedge_angle_deg", s->wedge_angle_deg, Range::in_half_open(0, 60)); });
  read([&] {
    const YAML::Node v = r.node("wedge_footprint_m");
    if (!v) return;
    try {
      const auto f = world::io::read_numbers(v, file, "wedge_footprint_m", Count::exactly(2),
                                             Range::in(0.09, 1.0));
      s->wedge_footprint_m = Eigen::Vector2d(f[0], f[1]);
    } catch (const YamlError&) {
      r.fail(v,
             "'wedge_footprint_m' must be two lengths [along the rise, across] in metres, "
             "each from 0.09 to 1 (expected e.g. wedge_footprint_m: [0.10, 0.16])");
    }
  });
  read([&] { r.get("rig_start_deg", s->rig_start_deg); });
  read([&] { r.get("arm_start_deg", s->arm_start_deg, Count::between(1, 64)); });
  read([&] {
    if (const YAML::Node v = r.node("noise")) read_noise(v, file, errors, &s->noise);
  });
  read([&] {
    // A number first, so that `runs: 10.0` counts as 10 as it always has.
    double d = 0;
    const YAML::Node v = r.node("runs");
    if (!v) return;
    d = world::io::read_number(v, file, "runs");
    if (d < 1 || d != std::floor(d) || d > 1e6)
      r.fail(v, fmt::format("'runs' is {} (expected a whole number from 1 to 1000000, e.g. runs: "
                            "10)",
                            d));
    s->runs = static_cast<int>(d);
  });
  read([&] { r.get("seed", s->seed); });
  read([&] { r.get("time_limit_s", s->time_limit_s, Range::positive()); });
  read([&] {
    const YAML::Node v = r.node("random_from");
    if (!v) return;
    if (!v.IsSequence() || v.size() == 0)
      r.fail(v,
             "'random_from' must be a non-empty list of scenario names (expected e.g. "
             "[C-1 near, C-2 left])");
    s->random_from.clear();
    for (const auto& e : v) {
      read([&] {
        s->random_from.push_back(world::io::read_text(e, file, "random_from", Text::kNonEmpty));
      });
    }
  });
  read([&] {
    std::vector<double> range;
    if (!r.get("random_rig_offset_deg", range, Count::exactly(2))) return;
    if (!(range[0] <= range[1]))
      r.fail(r.node("random_rig_offset_deg"),
             "'random_rig_offset_deg' needs min <= max (expected [min, max])");
    s->random_rig_offset_min_deg = range[0];
    s->random_rig_offset_max_deg = range[1];
  });
  read([&] {
    if (const YAML::Node v = r.node("jitter")) read_jitter(v, file, errors, &s->jitter);
  });
  read([&] {
    const YAML::Node v = r.node("targets");
    if (!v) return;
    for (const char* key :
         {"target", "on_wedge", "wedge_angle_deg", "wedge_footprint_m", "random_from"})
      if (r.has(key))
        errors.add(file, key_node(m, key).Mark(),
                   fmt::format("'{}' and 'targets' in one scenario (expected the placement and "
                               "wedge keys in the 'targets' entries; no random_from with "
                               "'targets')",
                               key));
    world::sim::TargetPlacement defaults;
    defaults.wedge_angle_deg = s->wedge_angle_deg;
    const std::vector<world::sim::TargetEntry> list =
        world::sim::target_list_from_yaml(v, file, defaults);
    s->targets.clear();
    for (const auto& e : list)
      s->targets.push_back({e.tag_id, {e.placement.position_m, e.placement.rpy_deg}});
    const world::sim::TargetPlacement& first = list.front().placement;
    s->target = s->targets.front().placement;
    s->on_wedge = first.on_wedge;
    if (first.on_wedge) {
      s->wedge_angle_deg = first.wedge_angle_deg;
      s->wedge_footprint_m = first.wedge_footprint_m;
    }
  });
  for (const auto& e : r.unknown_keys()) errors.add(e);
}

std::string default_setting(const Scenario& s) {
  std::string setting = s.name;
  if (!s.category.empty() && setting.rfind(s.category, 0) == 0)
    setting = setting.substr(s.category.size());
  while (!setting.empty() &&
         (setting.front() == ' ' || setting.front() == '-' || setting.front() == '_'))
    setting.erase(setting.begin());
  return setting.empty() ? "*" : setting;
}

// Uniform double in [0, 1) from the top 53 bits: the same on every platform
// (std::uniform_real_distribution is not specified bit for bit).
double unit_draw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform in [-half_width, half_width).
double symmetric_draw(std::mt19937_64& rng, double half_width) {
  return (2.0 * unit_draw(rng) - 1.0) * half_width;
}

// Moves the resolved placement by the row's jitter. Its own stream (the seed
// mixed with a constant other than the C-4 draw's), drawn in a fixed order
// and always all four numbers, so that changing one magnitude leaves the
// other draws of a seed where they were.
void apply_jitter(const PlacementJitter& j, std::uint64_t seed, ResolvedScenario* r) {
  if (!j.any()) return;
  std::mt19937_64 rng(seed ^ 0xD1B54A32D192ED03ULL);
  const double dx = symmetric_draw(rng, j.position_m);
  const double dy = symmetric_draw(rng, j.position_m);
  const double dyaw = symmetric_draw(rng, j.yaw_deg);
  const double drig = symmetric_draw(rng, j.rig_start_deg);
  r->target.position_m.x() += dx;
  r->target.position_m.y() += dy;
  r->target.rpy_deg.z() += dyaw;
  r->rig_start_deg += drig;
}

}  // namespace

const Scenario* ScenarioFile::find(const std::string& name) const {
  for (const auto& s : scenarios)
    if (s.name == name) return &s;
  return nullptr;
}

namespace {

ScenarioFile read_scenario_file(const YAML::Node& root, const std::string& path, ErrorList& p) {
  ScenarioFile file;
  file.path = path;
  if (!root.IsMap())
    world::io::fail(path, root,
                    "a scenario file must be a mapping (expected 'scenarios:' with a list)");
  MapReader top(root, path, "", "the scenario file");
  top.allow("defaults");
  top.allow("scenarios");
  for (const auto& e : top.unknown_keys()) p.add(e);
  Scenario defaults;
  defaults.file = path;
  if (const YAML::Node d = root["defaults"]) {
    if (!d.IsMap()) {
      p.add(path, d.Mark(),
            "'defaults' must be a mapping of scenario keys (expected e.g. {noise: ideal})");
    } else {
      read_fields(d, path, p, &defaults, /*is_defaults=*/true);
    }
  }
  const YAML::Node list = root["scenarios"];
  if (!list) world::io::fail(path, root, "missing 'scenarios' (expected a list of scenarios)");
  if (!list.IsSequence() || list.size() == 0)
    world::io::fail(path, list,
                    "'scenarios' must be a non-empty list (expected '- name: ...' entries)");
  std::set<std::string> names;
  std::vector<YAML::Node> items;  // the entry each of file.scenarios came from
  for (const auto& item : list) {
    if (!item.IsMap()) {
      p.add(path, item.Mark(),
            "a scenario must be a mapping (expected name, category, target, ...)");
      continue;
    }
    Scenario s = defaults;
    s.setting.clear();
    s.name.clear();
    s.file = path;
    s.line = item.Mark().line + 1;
    read_fields(item, path, p, &s, /*is_defaults=*/false);
    if (s.name.empty() && !item["name"])
      p.add(path, item.Mark(), "scenario without 'name' (expected name: <text>)");
    if (s.category.empty() && !item["category"])
      p.add(path, item.Mark(),
            "scenario '" + s.name + "' has no 'category' (expected e.g. category: C-1)");
    if (!s.name.empty() && !names.insert(s.name).second)
      p.add(path, item["name"].Mark(),
            "duplicate scenario name '" + s.name + "' (expected unique names)");
    if (s.setting.empty()) s.setting = default_setting(s);
    file.scenarios.push_back(std::move(s));
    items.push_back(item);
  }
  // random_from must name rows of this file that are not random themselves.
  for (std::size_t i = 0; i < file.scenarios.size(); ++i) {
    const Scenario& s = file.scenarios[i];
    // Not list[i]: entries that are not mappings were skipped above.
    const YAML::Node& item = items[i];
    for (const auto& n : s.random_from) {
      const Scenario* src = file.find(n);
      const YAML::Mark mark = item["random_from"] ? item["random_from"].Mark() : item.Mark();
      if (!src) {
        std::vector<std::string> choices;
        for (const auto& o : file.scenarios)
          if (o.random_from.empty()) choices.push_back(o.name);
        p.add(path, mark,
              fmt::format("random_from names unknown scenario '{}' (expected one of {}{})", n,
                          fmt::join(choices, ", "), world::io::did_you_mean_hint(n, choices)));
      } else if (!src->random_from.empty()) {
        p.add(path, mark,
              "random_from names '" + n + "', itself a random row (expected a fixed placement)");
      }
    }
  }
  return file;
}

}  // namespace

ScenarioFile parse_scenario_text(const std::string& text, const std::string& path) {
  ErrorList p;
  ScenarioFile file;
  p.attempt([&] { file = read_scenario_file(world::io::parse_yaml(text, path), path, p); });
  if (!p.empty()) {
    p.sort_by_position();
    throw ScenarioError(p.text());
  }
  return file;
}

ScenarioFile load_scenario_file(const std::string& path) {
  return world::io::rethrow_as<ScenarioError>(
      [&] { return parse_scenario_text(world::io::read_text_file(path, "scenario file"), path); });
}

ScenarioSelection parse_scenario_selection(const std::string& spec) {
  ScenarioSelection sel;
  const auto hash = spec.find('#');
  sel.path = spec.substr(0, hash);
  if (hash != std::string::npos) sel.name = spec.substr(hash + 1);
  if (sel.path.empty())
    throw ScenarioError("--scenario '" + spec +
                        "' names no scenario file before '#' (expected S.yaml#NAME, e.g. "
                        "missions/scenarios/table1.yaml#" +
                        (sel.name.empty() ? std::string("C-1 near") : sel.name) + ")");
  return sel;
}

Scenario select_scenario(const ScenarioFile& file, const std::string& name) {
  std::string choices;
  for (const auto& s : file.scenarios)
    choices += (choices.empty() ? "" : ", ") + ("'" + s.name + "'");
  if (name.empty()) {
    if (file.scenarios.size() == 1) return file.scenarios.front();
    throw ScenarioError(file.path + ":1:1: the file has " + std::to_string(file.scenarios.size()) +
                        " scenarios; pick one with " + file.path + "#NAME (expected one of " +
                        choices + ")");
  }
  if (const Scenario* s = file.find(name)) return *s;
  throw ScenarioError(file.path + ":1:1: no scenario named '" + name + "' (expected one of " +
                      choices + ")");
}

Scenario select_scenario(const std::string& spec) {
  const ScenarioSelection sel = parse_scenario_selection(spec);
  return select_scenario(load_scenario_file(sel.path), sel.name);
}

ResolvedScenario resolve_scenario(const ScenarioFile& file, const Scenario& scenario,
                                  std::uint64_t seed) {
  ResolvedScenario r;
  r.scenario = scenario;
  r.seed = seed;
  r.target = scenario.target;
  r.on_wedge = scenario.on_wedge;
  r.wedge_angle_deg = scenario.on_wedge ? scenario.wedge_angle_deg : 0.0;
  r.wedge_footprint_m = scenario.wedge_footprint_m;
  r.rig_start_deg = scenario.rig_start_deg;
  r.arm_start_deg = scenario.arm_start_deg;
  if (scenario.random_from.empty()) {
    apply_jitter(scenario.jitter, seed, &r);
    r.targets = scenario.targets;
    if (!r.targets.empty()) r.targets.front().placement = r.target;
    return r;
  }

  // A stream of its own (seed mixed with a constant) so that the world's
  // noise, seeded with the same number, draws independently of the placement.
  std::mt19937_64 rng(seed ^ 0x9E3779B97F4A7C15ULL);
  const std::size_t pick =
      static_cast<std::size_t>(unit_draw(rng) * static_cast<double>(scenario.random_from.size()));
  const std::string& from = scenario.random_from[std::min(pick, scenario.random_from.size() - 1)];
  const Scenario* src = file.find(from);
  if (!src) throw ScenarioError(file.path + ": random_from names unknown scenario '" + from + "'");
  const double offset_deg =
      scenario.random_rig_offset_min_deg +
      unit_draw(rng) * (scenario.random_rig_offset_max_deg - scenario.random_rig_offset_min_deg);
  r.drawn_from = from;
  // The search pose goes with the placement (a row may need its own view).
  if (!src->arm_start_deg.empty()) r.arm_start_deg = src->arm_start_deg;
  r.on_wedge = src->on_wedge;
  r.wedge_angle_deg = src->on_wedge ? src->wedge_angle_deg : 0.0;
  r.wedge_footprint_m = src->wedge_footprint_m;
  // The source row's placement is relative to the arm at the source row's
  // rig start; carry it around the pivot so that it sits offset_deg away from
  // where this row's rig starts.
  const double turn = (scenario.rig_start_deg + offset_deg - src->rig_start_deg) * kPi / 180.0;
  const Eigen::Vector3d p = src->target.position_m;
  r.target.position_m = Eigen::Vector3d(std::cos(turn) * p.x() - std::sin(turn) * p.y(),
                                        std::sin(turn) * p.x() + std::cos(turn) * p.y(), p.z());
  r.target.rpy_deg = src->target.rpy_deg;
  r.target.rpy_deg.z() += turn * 180.0 / kPi;
  apply_jitter(scenario.jitter, seed, &r);
  return r;
}

}  // namespace dock6d::tools
