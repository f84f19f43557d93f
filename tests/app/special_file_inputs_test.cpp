// Input files that never end (/dev/zero, a FIFO) are bad input, not a hang:
// the world, scenario and fault loaders, and `dock6d run` with them, say so and
// (for the command) exit 2. Each case runs in a child with an alarm.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>

#include "app/faults.hpp"
#include "app/scenario.hpp"
#include "tests/support/bounded_run.hpp"
#include "tests/support/what_thrown.hpp"
#include "world/sim/world_options.hpp"

using dock6d::testing::run_bounded;

namespace {

void load_world(const std::string& path) { dock6d::world::sim::load_world_options(path); }
void load_scenario(const std::string& path) { dock6d::tools::load_scenario_file(path); }
void load_faults(const std::string& path) { dock6d::tools::load_fault_plan(path); }

// What the loader threw as `Error` ("" when it threw nothing).
template <typename Error, void (*load)(const std::string&)>
std::string thrown(const std::string& path) {
  return dock6d::testing::what_thrown<Error>([&] { load(path); });
}

struct Fifo {
  std::string path =
      (std::filesystem::temp_directory_path() / ("dock6d_input_fifo_" + std::to_string(getpid())))
          .string();
  Fifo() { EXPECT_EQ(mkfifo(path.c_str(), 0600), 0); }
  ~Fifo() { std::filesystem::remove(path); }
};

// One loader and one file that never ends: the error must start with
// "PATH:1:1:" and then `message`.
struct SpecialFile {
  const char* name;
  std::string (*load)(const std::string& path);
  bool fifo;  // a FIFO, else /dev/zero
  const char* message;
};

const SpecialFile kCases[] = {
    {"WorldFileDevZero", thrown<dock6d::world::sim::WorldFileError, load_world>, false, ""},
    {"WorldFileFifo", thrown<dock6d::world::sim::WorldFileError, load_world>, true, ""},
    {"ScenarioFileDevZero", thrown<dock6d::tools::ScenarioError, load_scenario>, false, ""},
    {"ScenarioFileFifo", thrown<dock6d::tools::ScenarioError, load_scenario>, true, ""},
    {"FaultFileDevZero", thrown<std::runtime_error, load_faults>, false,
     " cannot open the file: not a regular file"},
    {"FaultFileFifo", thrown<std::runtime_error, load_faults>, true,
     " cannot open the file: not a regular file"},
};

void PrintTo(const SpecialFile& c, std::ostream* os) { *os << c.name; }

class SpecialFileInputs : public ::testing::TestWithParam<SpecialFile> {};

TEST_P(SpecialFileInputs, IsAnErrorNotAHang) {
  const SpecialFile& c = GetParam();
  std::optional<Fifo> fifo;
  if (c.fifo) fifo.emplace();
  const std::string path = c.fifo ? fifo->path : "/dev/zero";
  EXPECT_EQ(run_bounded([&] { return c.load(path).find(path + ":1:1:" + c.message) == 0 ? 0 : 1; }),
            0);
}

INSTANTIATE_TEST_SUITE_P(, SpecialFileInputs, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<SpecialFile>& i) {
                           return std::string(i.param.name);
                         });

TEST(SpecialFileRun, RunWithDevZeroWorldExitsTwo) {
  const std::string cmd = std::string("timeout 20 ") + DOCK6D_BINARY + " run " + DOCK6D_SOURCE_DIR +
                          "/missions/dock.yaml --world /dev/zero --out " +
                          (std::filesystem::temp_directory_path() / "dock6d_devzero_run").string() +
                          " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
