// The replay viewer's page files (app/replay/web/: the HTML templates, the
// shared head, the style and the scripts), embedded in the binary at build
// time by app/replay/embed_web.cmake, so `dock6d view` works from an
// installed dock6d with no source tree.
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace dock6d::tools {

struct WebAsset {
  std::string_view name;  // the file name, e.g. "replay.html"
  std::string_view text;  // its bytes
};

// Every embedded file, in file-name order.
std::span<const WebAsset> web_assets();

// The embedded file `name`, or nothing.
inline std::optional<std::string_view> web_asset(std::string_view name) {
  for (const WebAsset& a : web_assets())
    if (a.name == name) return a.text;
  return std::nullopt;
}

}  // namespace dock6d::tools
