// Output files written to a temporary name beside the target and renamed when complete,
// so a failed run never leaves a partial file.
#pragma once
#include <string>

namespace medmesh {

/// Writes `contents` to `path` atomically (temporary file in the same folder, then rename).
/// \throw InputError if the folder does not exist or is not writable (a bad output path is
///        the user's input).
void write_file_atomic(const std::string& path, const std::string& contents);

}  // namespace medmesh
