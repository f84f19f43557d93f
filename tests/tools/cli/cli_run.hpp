// Running the dock6d command from the CLI tests: exit code and the whole
// output (stdout and stderr), optionally from another folder.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace dock6d::testing {

struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr
};

inline CliRun dock6d_in(const std::string& dir, const std::string& args) {
  const std::string cmd = (dir.empty() ? "" : "cd '" + dir + "' && ") + std::string(DOCK6D_BINARY) +
                          " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  CliRun r;
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CliRun dock6d_cli(const std::string& args) { return dock6d_in("", args); }

}  // namespace dock6d::testing
