// Opening an input file with the one-line errors of medmesh (missing, a folder, unreadable).
#pragma once
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/errors.hpp"

namespace medmesh {

/// Opens `path` for binary reading. \throw InputError naming the file if it does not exist, is a
/// directory or cannot be opened.
inline std::ifstream open_input_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path + ": no such file");
  if (fs::is_directory(st)) throw InputError(path + ": cannot read: is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file for reading");
  return in;
}

/// The whole content of `path`. \throw InputError as open_input_file, or if reading fails.
inline std::string read_input_file(const std::string& path) {
  std::ifstream in = open_input_file(path);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path + ": cannot read the file");
  return data;
}

}  // namespace medmesh
