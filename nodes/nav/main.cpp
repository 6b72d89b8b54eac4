// corvus-nav: navigation's step component of the launch's scenario
// (nodes/nav/nav_components.hpp) run by the graph runner (nodes/graph/step_node.hpp).
#include "nodes/graph/step_node.hpp"
#include "nodes/nav/nav_components.hpp"

int main(int argc, char** argv) {
  using namespace corvus;
  return graph::run_components<nav::EarthImagingNavComponent, nav::SmallBodyNavComponent>(
      "nav", argc, argv);
}
