// corvus-executive: the mode executive's step component of the launch's scenario
// (nodes/executive/executive_components.hpp) run by the graph runner (nodes/graph/step_node.hpp).
#include "nodes/executive/executive_components.hpp"
#include "nodes/graph/step_node.hpp"

int main(int argc, char** argv) {
  using namespace corvus;
  return graph::run_components<executive::EarthImagingExecutiveComponent,
                               executive::SmallBodyExecutiveComponent>("executive", argc, argv);
}
