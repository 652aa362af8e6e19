// Test helpers for the `headtrack` command line: run the built binary and read what it printed.
// Needs HEADTRACK_BIN_DIR (the build's bin directory), which tests/CMakeLists.txt defines.
// Thread safety: stateless; each call starts its own process.
// Errors: a run that cannot start or ends by a signal returns -1.
#ifndef HEADTRACK_TESTS_CORE_CLI_TEST_UTIL_H_
#define HEADTRACK_TESTS_CORE_CLI_TEST_UTIL_H_

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "core/file_util.h"
#include "gtest/gtest.h"

namespace headtrack::cli_test {

inline std::string HeadtrackBinary() { return std::string(HEADTRACK_BIN_DIR) + "/headtrack"; }

// Runs `headtrack args` with stdout and stderr in the file `log`; returns the exit code. When
// `output` is given, it receives the log's text.
inline int RunHeadtrack(const std::string& args, const std::string& log, std::string* output = nullptr) {
  const std::string command = HeadtrackBinary() + " " + args + " >" + log + " 2>&1";
  const int status = std::system(command.c_str());
  if (output != nullptr) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    *output = text.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Simulates a quick 12-frame movie under `dir` and trains a model on it: the movie's directory in
// *movie, the model's path in *model. False when either command fails; `log` then holds why.
inline bool SimulateAndTrainQuick(const std::string& dir, const std::string& log, std::string* movie,
                                  std::string* model) {
  if (RunHeadtrack("simulate --preset quick --frames 12 --sequences 1 --out " + dir + "/movies", log) != 0) return false;
  *movie = dir + "/movies/seq00_s01";
  *model = dir + "/model.htm";
  return PathExists(*movie) && RunHeadtrack("train --out " + *model + " " + *movie, log) == 0;
}

// A fixture whose tests skip, saying why, when the binary was not built.
class CommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!PathExists(HeadtrackBinary())) GTEST_SKIP() << "the headtrack binary is not built";
  }
};

}  // namespace headtrack::cli_test

#endif  // HEADTRACK_TESTS_CORE_CLI_TEST_UTIL_H_
