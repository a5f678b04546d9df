// The main() of every Google Benchmark binary here: the build's revision and the machine go into the run's
// context (the JSON's "context", the console's header), so that a kept result names what it measured.
#include <benchmark/benchmark.h>

#include "core/build_info.h"
#include "core/machine_info.h"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("revision", dcuprl::git_revision());
  benchmark::AddCustomContext("machine", dcuprl::machine_description());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
