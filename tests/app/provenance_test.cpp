// app/provenance: the tree hash tells trees apart and is stable, the build
// info is filled in, the data folder holds the default world and scenario.
#include "app/provenance.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "executive/builtin_nodes.hpp"
#include "executive/loader.hpp"

namespace dock6d::tools {
namespace {

std::string hash_of(const std::string& yaml) {
  exec::Registry r;
  exec::register_builtin_nodes(r);
  const exec::LoadResult loaded = exec::load_mission_text(yaml, "m.yaml", r);
  EXPECT_TRUE(loaded.ok()) << loaded.report();
  return loaded.ok() ? tree_hash(loaded.tree->root()) : "";
}

TEST(Provenance, TreeHashIsStableAndSeesEveryEdit) {
  const std::string a = "mission: a\ntree: {sequence: [{wait: {duration_s: 1}}]}\n";
  EXPECT_EQ(hash_of(a), hash_of(a));
  EXPECT_EQ(hash_of(a).size(), 16u);
  EXPECT_EQ(hash_of(a), hash_of("# a comment\n" + a));
  EXPECT_NE(hash_of(a), hash_of("mission: a\ntree: {sequence: [{wait: {duration_s: 2}}]}\n"));
  EXPECT_NE(hash_of(a), hash_of("mission: a\ntree: {fallback: [{wait: {duration_s: 1}}]}\n"));
}

TEST(Provenance, BuildInfoAndDataFolder) {
  EXPECT_FALSE(build_info().version.empty());
  EXPECT_FALSE(build_info().git_commit.empty());
  EXPECT_FALSE(build_info().build_type.empty());
  EXPECT_NE(version_line().find(build_info().git_commit), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(data_dir() + "/worlds/default.yaml")) << data_dir();
  EXPECT_TRUE(std::filesystem::exists(data_dir() + "/scenarios/table1.yaml")) << data_dir();
}

}  // namespace
}  // namespace dock6d::tools
