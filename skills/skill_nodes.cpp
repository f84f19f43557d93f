// register_skill_nodes: every skill node type in one call.
#include "skills/skill_nodes.hpp"

namespace dock6d::skills {
namespace nodes {
void register_centring_nodes(exec::Registry& r, SkillContext& ctx);
void register_manipulation_nodes(exec::Registry& r, SkillContext& ctx);
}  // namespace nodes

void register_skill_nodes(exec::Registry& registry, SkillContext& context) {
  nodes::register_centring_nodes(registry, context);
  nodes::register_manipulation_nodes(registry, context);
}

SkillContext& unbound_skill_context() {
  static SkillContext context;
  return context;
}

}  // namespace dock6d::skills
