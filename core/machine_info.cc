#include "core/machine_info.h"

#include <cmath>
#include <fstream>
#include <thread>

namespace dcuprl {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "an unknown CPU";
}

std::string machine_description() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0;
  in >> key >> kib;  // MemTotal: N kB
  return cpu_model() + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
         std::to_string(static_cast<long>(std::lround(kib / 1024 / 1024))) + " GiB";
}

}  // namespace dcuprl
