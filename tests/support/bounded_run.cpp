// See bounded_run.hpp.
#include "tests/support/bounded_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

namespace dock6d::testing {

int run_bounded(const std::function<int()>& body, unsigned seconds) {
  const pid_t pid = fork();
  if (pid == 0) {
    alarm(seconds);
    int rc = 3;
    try {
      rc = body();
    } catch (...) {
      rc = 4;
    }
    std::_Exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace dock6d::testing
