// A check before a write that HDF5 cannot fail cleanly: H5Ocopy into a file on a full disk crashes inside
// the library (HDF5 1.10, SIGSEGV in H5T_close_real), so the joins that copy block files into one check
// that the space is there first and fail with a RunError naming the path when it is not.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dcuprl {

// Throws RunError unless the file system holding `path` (or its nearest existing parent folder) has at
// least `bytes` free.
void require_free_space(const std::string& path, uint64_t bytes);
// The total size of these files (what joining them needs, at most).
uint64_t total_file_size(const std::vector<std::string>& paths);

}  // namespace dcuprl
