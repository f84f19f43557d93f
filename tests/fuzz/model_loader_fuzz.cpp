// libFuzzer target for the module/chain YAML loaders (world/model/chain_io):
// no input, however broken, may crash or hang them. Each input is parsed both
// as a module file and as a chain file (from text, no temp files); each parse
// must either return a valid model (is_valid) or throw the typed ModelError
// with a message. Any other exception escapes and libFuzzer reports it; an
// invalid model that was returned traps.
//
// Chain files may name module files; they resolve against world/data/ of the
// source tree, so `module: superbot_module.yaml` loads the real module.
#include <cstddef>
#include <cstdint>
#include <string>

#include "world/model/chain_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dock6d::world::model;
  static const std::string base_dir = default_data_dir();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ModuleSpec m = parse_module(text, "fuzz_module.yaml");
    if (!m.is_valid()) __builtin_trap();  // returned, yet not a valid module
  } catch (const ModelError& e) {
    if (e.message().empty()) __builtin_trap();  // a failed load must say why
  }
  try {
    const Chain c = parse_chain(text, "fuzz_chain.yaml", base_dir);
    if (!c.is_valid()) __builtin_trap();  // returned, yet not a valid chain
  } catch (const ModelError& e) {
    if (e.message().empty()) __builtin_trap();
  }
  return 0;
}
