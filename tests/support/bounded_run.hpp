// Runs a piece of test code in a forked child with an alarm, so that a
// regression that hangs (an input file that never ends) fails in seconds
// instead of stalling the whole test run.
#pragma once

#include <functional>

namespace dock6d::testing {

// Runs `body` in a child killed after `seconds`; returns its exit code, 4 if
// an exception escaped it, or -1 if it was killed (a hang) or crashed.
int run_bounded(const std::function<int()>& body, unsigned seconds = 5);

}  // namespace dock6d::testing
