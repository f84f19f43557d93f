// libFuzzer target for the mission loader: no input, however broken, may
// crash it or hang it; a mission that loads is then ticked a few times.
//
// One input can hold several files, so subtree includes (and their cycles)
// are fuzzed too: the text up to the first line "#file NAME" is main.yaml,
// each "#file NAME" line starts another file.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "executive/builtin_nodes.hpp"
#include "executive/loader.hpp"

namespace {

std::map<std::string, std::string> split_files(const std::string& input) {
  std::map<std::string, std::string> files;
  std::string name = "main.yaml";
  std::size_t pos = 0;
  for (;;) {
    const std::size_t next = input.find("\n#file ", pos);
    if (next == std::string::npos) {
      files[name] = input.substr(pos);
      break;
    }
    files[name] = input.substr(pos, next + 1 - pos);
    const std::size_t eol = input.find('\n', next + 7);
    name = input.substr(next + 7, eol == std::string::npos ? std::string::npos : eol - next - 7);
    if (eol == std::string::npos) {
      files[name] = "";
      break;
    }
    pos = eol + 1;
  }
  return files;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dock6d::exec;
  static const Registry registry = [] {
    Registry r;
    register_builtin_nodes(r);
    return r;
  }();
  const auto files = split_files(std::string(reinterpret_cast<const char*>(data), size));
  LoadOptions options;
  options.read_file = [&files](const std::string& path) -> std::optional<std::string> {
    auto it = files.find(path);
    if (it == files.end()) return std::nullopt;
    return it->second;
  };
  LoadResult loaded = load_mission_file("main.yaml", registry, options);
  if (loaded.ok()) {
    loaded.tree->context().set_log([](std::string_view, const Node&, std::string_view) {});
    Tree& tree = *loaded.tree;
    for (int i = 0; i < 50 && !is_done(tree.tick()); ++i) tree.sim_clock().advance(0.1);
    tree.halt();
  } else if (loaded.diagnostics.empty()) {
    __builtin_trap();  // a failed load must say why
  }
  return 0;
}
