// The machine a measurement ran on, as tables and results name it: "AMD EPYC, 2 cores, 24 GiB" (the same
// text as the workflow's result parts).
#pragma once
#include <string>

namespace dcuprl {

std::string cpu_model();            // /proc/cpuinfo's model name, or "an unknown CPU"
std::string machine_description();  // the CPU's model, its cores and the memory in GiB

}  // namespace dcuprl
