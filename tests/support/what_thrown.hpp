// The message of the error a call throws, for the tests of loaders that
// must say where and why a file is wrong.
#pragma once

#include <string>
#include <utility>

namespace dock6d::testing {

// The what() of the `Error` that `call()` throws; "" when it throws
// nothing (any other exception goes on to the test).
template <typename Error, typename Call>
std::string what_thrown(Call&& call) {
  try {
    std::forward<Call>(call)();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace dock6d::testing
