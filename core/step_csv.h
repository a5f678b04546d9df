// CSV logs keyed by a step in the first column (training metrics): a resumed run keeps the rows up to its
// checkpoint and rewrites what followed, so a log never holds rows of two attempts at the same steps.
#pragma once
#include <cstdint>
#include <string>

namespace dcuprl {

// Rewrites `path` (atomically) as `header` plus its existing rows whose step is <= last_step; creates it
// with the header alone when it does not exist. An older header is replaced by `header`.
void keep_csv_rows_through(const std::string& path, const std::string& header, int64_t last_step);

}  // namespace dcuprl
