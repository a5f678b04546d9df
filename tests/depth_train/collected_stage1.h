// A small stage1 collect (3 sequences of 14 frames, seed 2), written once per test process by the real
// collect executable and shared by the data tests.
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "../cli_runner.h"

namespace dcuprl::testing {

inline const std::string& collected_stage1() {
  static const std::string path = [] {
    const std::string dir = fresh_dir("depth_data");
    const std::string out = dir + "/seq.h5";
    const CommandResult r = run_tool("collect", "--world stage1 --sequences 3 --length 14 --seed 2 --out " + out +
                                                    " --registry " + dir + "/registry.sqlite");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }();
  return path;
}

}  // namespace dcuprl::testing
