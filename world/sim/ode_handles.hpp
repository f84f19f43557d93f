// RAII owners of ODE handles. ODE itself is initialised once per process
// (dInitODE2) while any OdeLibrary lives, and closed (dCloseODE) when the
// last one goes; a SimWorld owns one, declared first so it is destroyed last.
#pragma once

#include <ode/ode.h>

#include <memory>

namespace dock6d::world::sim {

class OdeLibrary {
 public:
  OdeLibrary();
  ~OdeLibrary();
  OdeLibrary(const OdeLibrary&) = delete;
  OdeLibrary& operator=(const OdeLibrary&) = delete;
};

struct WorldDeleter {
  void operator()(dxWorld* w) const { dWorldDestroy(w); }
};
struct SpaceDeleter {
  void operator()(dxSpace* s) const { dSpaceDestroy(s); }  // destroys its geoms
};
struct JointGroupDeleter {
  void operator()(dxJointGroup* g) const { dJointGroupDestroy(g); }
};

using WorldHandle = std::unique_ptr<dxWorld, WorldDeleter>;
using SpaceHandle = std::unique_ptr<dxSpace, SpaceDeleter>;
using JointGroupHandle = std::unique_ptr<dxJointGroup, JointGroupDeleter>;

}  // namespace dock6d::world::sim
