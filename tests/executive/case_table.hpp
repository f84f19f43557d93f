// A table of test cases as parameterised tests: each row (a TickCase,
// conformance.hpp, or a RunCase, run_case.hpp: any struct with a `name`) is
// the test Suite.Test/<its name>, run by run(row).
//
//   const RunCase kCases[] = {RunCase("AllFailingGivesTheLastReason", ...), ...};
//   CASE_TABLE(Fallback, Runs, expect_run, kCases);  // the tests Fallback.Runs/<name>
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

namespace dock6d::exec::test {

template <class Case>
std::string row_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name;
}

}  // namespace dock6d::exec::test

#define CASE_TABLE(Suite, Test, run, cases)                                                    \
  class Suite : public ::testing::TestWithParam<std::remove_cvref_t<decltype((cases)[0])>> {}; \
  TEST_P(Suite, Test) { run(GetParam()); }                                                     \
  INSTANTIATE_TEST_SUITE_P(, Suite, ::testing::ValuesIn(cases),                                \
                           ::dock6d::exec::test::row_name<Suite::ParamType>)
