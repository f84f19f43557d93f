// A loader on world/io's reader that documents an error type of its own
// throws the reader's YamlError again as that type, with the same text.
#pragma once

#include "world/io/yaml_reader.hpp"

namespace dock6d::world::io {

// Runs f(); a YamlError it throws is thrown again as an `Error` of the same
// text.
template <class Error, class F>
auto rethrow_as(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const YamlError& e) {
    throw Error(e.what());
  }
}

}  // namespace dock6d::world::io
