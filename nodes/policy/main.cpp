// corvus-policy: the policy's step component of the launch's scenario
// (nodes/policy/policy_components.hpp) run by the graph runner (nodes/graph/step_node.hpp).
#include "nodes/graph/step_node.hpp"
#include "nodes/policy/policy_components.hpp"

int main(int argc, char** argv) {
  using namespace corvus;
  return graph::run_components<policy::EarthImagingPolicyComponent,
                               policy::SmallBodyPolicyComponent>("policy", argc, argv);
}
