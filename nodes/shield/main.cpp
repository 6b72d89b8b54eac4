// corvus-shield: the shield's step component of the launch's scenario
// (nodes/shield/shield_components.hpp) run by the graph runner (nodes/graph/step_node.hpp).
#include "nodes/graph/step_node.hpp"
#include "nodes/shield/shield_components.hpp"

int main(int argc, char** argv) {
  using namespace corvus;
  return graph::run_components<shield::EarthImagingShieldComponent,
                               shield::SmallBodyShieldComponent>("shield", argc, argv);
}
