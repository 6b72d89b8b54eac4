#include "sim/base/code_version.hpp"

namespace corvus {

std::string build_code_version() {
  return code_version();
}

}  // namespace corvus
