#pragma once
// Writing result files so that a killed run never leaves half a file: write
// to a temporary next to the target, then rename (atomic on POSIX).
#include <string>

namespace granbend {

void write_file_atomically(const std::string& path, const std::string& contents);
std::string read_file(const std::string& path);  // throws InputError if unreadable

}  // namespace granbend
