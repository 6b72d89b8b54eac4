// Run by ctest after every DDS test (fixture cleanup): removes the stale Fast DDS shared-memory
// port files of the test domains. A test process cannot do it itself, since Fast DDS keeps its
// shared-memory ports mapped until the process exits. Files a live process uses are kept.
#include <cstdio>
#include <set>
#include <string>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/shm_cleanup.hpp"

int main() {
  std::set<std::string> ports;
  for (int domain = 150; domain <= corvus::dds::kMaxDomainId; ++domain)  // the tests' domains
    ports.merge(corvus::dds::shm_port_file_names(domain));
  corvus::dds::ShmCleanupOptions o;
  o.select = [&](std::string_view name) { return ports.count(std::string(name)) > 0; };
  const corvus::dds::ShmCleanupReport report = corvus::dds::clean_stale_shm_files(o);
  std::printf("removed %zu stale port files of the test domains; %zu in use kept\n",
              report.removed.size(), report.in_use.size());
  for (const std::string& e : report.errors) std::fprintf(stderr, "%s\n", e.c_str());
  return report.errors.empty() ? 0 : 1;
}
