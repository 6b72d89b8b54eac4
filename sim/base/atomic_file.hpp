// Writes a whole file or nothing: the text goes to a temporary beside the target, then is renamed
// over it, so an interrupted or failed run never leaves a half-written result.
#pragma once

#include <string>

namespace corvus {

/// Throws std::runtime_error naming `path` if the file cannot be written or replaced, or if `path`
/// exists and is not a regular file (a directory, a device node, a FIFO, a symbolic link).
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace corvus
