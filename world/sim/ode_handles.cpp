// Process-wide, reference-counted ODE initialisation.
#include "world/sim/ode_handles.hpp"

#include <mutex>

namespace dock6d::world::sim {
namespace {
std::mutex& ode_mutex() {
  static std::mutex m;
  return m;
}
int& ode_users() {
  static int n = 0;
  return n;
}
}  // namespace

OdeLibrary::OdeLibrary() {
  std::lock_guard<std::mutex> lock(ode_mutex());
  if (ode_users()++ == 0) dInitODE2(0);
  // Each thread that steps a world needs its own ODE data.
  dAllocateODEDataForThread(dAllocateMaskAll);
}

OdeLibrary::~OdeLibrary() {
  std::lock_guard<std::mutex> lock(ode_mutex());
  if (--ode_users() == 0) dCloseODE();
}

}  // namespace dock6d::world::sim
