// The allocator settings of the robosched executable (robosched/common/allocator_tuning.hpp):
// a large input re-executes it with them, a small one does not, ROBOSCHED_MALLOC_TUNING=0 and a
// user's own GLIBC_TUNABLES keep the defaults, and the output is the same either way.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "robosched/common/allocator_tuning.hpp"
#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using robosched::testing::ReadText;
using robosched::testing::TempDir;

struct CliRun {
  int code;
  std::string out, err;
};

CliRun Cli(const TempDir& dir, const std::string& args, const std::string& env = "") {
  const std::string out = (dir.path() / "out").string(), err = (dir.path() / "err").string();
  const std::string cmd = fmt::format("env -u GLIBC_TUNABLES {} {} {} > {} 2> {} < /dev/null", env,
                                      ROBOSCHED_CLI, args, out, err);
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadText(out), ReadText(err)};
}

/// A `jobs:` scenario of `n` jobs (about 70 bytes a line).
std::string Jobs(int n) {
  std::string y = "name: many\nscheduler: rr\nquantum_s: 0.5\njobs:\n";
  for (int i = 0; i < n; ++i) {
    y += fmt::format("  - {{id: j{}, arrival_s: {}.{:03}, burst_s: {}.{:03}, priority: {}}}\n", i,
                     i * 3, (i * 7) % 1000, 1 + i % 5, (i * 13) % 1000, i % 4);
  }
  return y;
}

constexpr const char* kTuned = "allocator tuned for a large input";
constexpr const char* kDefault = "default allocator settings";

TEST(AllocatorTuningCli, ALargeInputRunsTunedWithTheSameOutput) {
  const TempDir dir;
  const std::string file = dir.Write("many.yaml", Jobs(20000));
  ASSERT_GE(fs::file_size(file), robosched::kTuneFromInputBytes);
  const CliRun tuned = Cli(dir, fmt::format("run {} --format csv -v", file));
  ASSERT_EQ(tuned.code, 0) << tuned.err;
  EXPECT_NE(tuned.err.find(kTuned), std::string::npos) << tuned.err;
  const CliRun plain =
      Cli(dir, fmt::format("run {} --format csv -v", file), "ROBOSCHED_MALLOC_TUNING=0");
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_NE(plain.err.find(kDefault), std::string::npos) << plain.err;
  EXPECT_EQ(tuned.out, plain.out);
  EXPECT_GT(tuned.out.size(), 20000u * 10);
}

TEST(AllocatorTuningCli, ASmallInputOrTheUsersOwnTunablesKeepTheDefaults) {
  const TempDir dir;
  const std::string small = dir.Write("few.yaml", Jobs(50));
  const CliRun few = Cli(dir, fmt::format("run {} -v", small));
  ASSERT_EQ(few.code, 0) << few.err;
  EXPECT_NE(few.err.find(kDefault), std::string::npos) << few.err;
  const std::string large = dir.Write("many.yaml", Jobs(20000));
  const CliRun own =
      Cli(dir, fmt::format("run {} --format csv -v", large), "GLIBC_TUNABLES=glibc.malloc.check=0");
  ASSERT_EQ(own.code, 0) << own.err;
  EXPECT_NE(own.err.find(kDefault), std::string::npos) << own.err;
}

}  // namespace
