#include "core/step_csv.h"

#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace dcuprl {

void keep_csv_rows_through(const std::string& path, const std::string& header, int64_t last_step) {
  std::string text = header + "\n";
  std::ifstream in(path);
  std::string line;
  for (bool first = true; std::getline(in, line); first = false) {
    if (line.empty() || first) continue;  // the first line is the (possibly older) header
    try {
      if (std::stoll(line.substr(0, line.find(','))) <= last_step) text += line + "\n";
    } catch (const std::exception&) {
      throw InputError(path + ": a row does not start with a step: '" + line.substr(0, 80) + "'");
    }
  }
  write_file_atomically(path, text);
}

}  // namespace dcuprl
