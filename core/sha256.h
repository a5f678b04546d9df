// SHA-256 of files and strings, for artifact records and world identity.
#pragma once
#include <string>

namespace dcuprl {

std::string sha256_hex(const std::string& bytes);
std::string sha256_file(const std::string& path);  // throws RunError naming the file

}  // namespace dcuprl
