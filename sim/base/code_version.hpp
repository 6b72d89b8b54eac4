// The code version stamped into results and policy files: `git describe --always --dirty` of the
// tree this build was made from.
#pragma once

#include <string>

namespace corvus {

/// Defined in the build's generated/code_version.cpp (the top-level CMakeLists.txt).
std::string code_version();

/// The git version this library was built from (`git describe --always --dirty` at build time).
std::string build_code_version();

}  // namespace corvus
