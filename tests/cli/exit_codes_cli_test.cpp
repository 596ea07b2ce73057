// The robosched executable: every error of the command line is bad input (exit 2) with a
// message naming the option and what was expected; --help and --version exit 0 and the help
// lists the exit codes.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::string kSrc = ROBOSCHED_SOURCE_DIR;
const std::string kCli = ROBOSCHED_CLI;

struct CliRun {
  int code;
  std::string out, err;
};

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliRun Shell(const std::string& command) {
  const fs::path base = fs::temp_directory_path() /
                        fmt::format("robosched_exit_codes_{}", static_cast<long>(::getpid()));
  const std::string cmd =
      fmt::format("{} > {}.out 2> {}.err", command, base.string(), base.string());
  const int status = std::system(cmd.c_str());
  CliRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadAll(base.string() + ".out"),
           ReadAll(base.string() + ".err")};
  fs::remove(base.string() + ".out");
  fs::remove(base.string() + ".err");
  return r;
}

CliRun Cli(const std::string& args) { return Shell(kCli + " " + args); }

std::string Paper() { return kSrc + "/experiments/scenarios/paper_setting1.yaml"; }
std::string Sweep() { return kSrc + "/experiments/sweeps/paper_jobs.yaml"; }

TEST(ExitCodesCli, ParserErrorsAreBadInputNamingTheOption) {
  struct Case {
    std::string args, message;
  };
  const fs::path out = fs::temp_directory_path() / "robosched_exit_codes_never_written.csv";
  const Case cases[] = {
      {"run /nonexistent/scenario.yaml", "File does not exist: /nonexistent/scenario.yaml"},
      {"run " + fs::temp_directory_path().string(), "is actually a directory"},
      {"run " + Paper() + " --quantum -3", "--quantum: expected seconds > 0"},
      {"run " + Paper() + " --quantum 0", "--quantum: expected seconds > 0"},
      {"run " + Paper() + " --quantum 1e300", "--quantum: expected seconds > 0 (at most 1e+09)"},
      {"run " + Paper() + " --scheduler lottery", "--scheduler"},
      {"validate " + Paper() + " --quantum -3", "--quantum: expected seconds > 0"},
      {"validate " + Paper() + " --add-obstacle 0.1,0.1", "--add-obstacle: '0.1,0.1': expected"},
      {"validate " + Paper() + " --add-obstacle 0.1,0.1,x,1,1,1", "'x' is not a finite number"},
      {"sweep " + Sweep() + " -o " + out.string() + " --shard 3/2", "--shard: expected 0 <= i < N"},
      {"sweep " + Sweep() + " -o " + out.string() + " --shard 1", "--shard: expected 0 <= i < N"},
      {"sweep " + Sweep() + " -o " + out.string() + " --points 5:2", "--points: empty range 5:2"},
      {"sweep " + Sweep() + " -o " + out.string() + " --points x:2", "--points: expected FROM:TO"},
      {"sweep " + Sweep() + " -o " + out.string() + " --resume --force", "--force"},
      {"summarize /nonexistent/r.csv", "File does not exist"},
      {"fake-robot --listen 127.0.0.1:0 --fault random:99999999999", "--fault random:N wants"},
      {"fake-robot --listen 127.0.0.1:0 --fault random:x", "--fault random:N wants"},
      {"nonesuch", "A subcommand is required"},
      {"", "A subcommand is required"},
  };
  for (const auto& c : cases) {
    const CliRun r = Cli(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(ExitCodesCli, HelpAndVersionExitZeroAndListTheCodes) {
  const CliRun help = Cli("--help");
  EXPECT_EQ(help.code, 0) << help.err;
  for (const char* code : {"0 done", "1 validation failed", "2 bad input", "3 stuck",
                           "4 a robot fault", "70 internal error"}) {
    EXPECT_NE(help.out.find(code), std::string::npos) << code << "\n" << help.out;
  }
  EXPECT_EQ(Cli("run --help").code, 0);
  const CliRun version = Cli("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_NE(version.out.find("robosched"), std::string::npos);
  // The setup script's help is its comment block, not its code.
  const CliRun script = Shell("ROBOSCHED_BUILD_DIR=/nonexistent " + kSrc + "/robosched --help");
  EXPECT_EQ(script.code, 0) << script.err;
  EXPECT_NE(script.out.find("./robosched table"), std::string::npos) << script.out;
  EXPECT_EQ(script.out.find("set -euo"), std::string::npos) << script.out;
}

TEST(ExitCodesCli, OutcomesKeepTheirCodes) {
  // A schedule that completes exits 0; one that is refused by the scenario reader exits 2.
  EXPECT_EQ(Cli("run " + Paper() + " --scheduler rr --quantum 30").code, 0);
  const fs::path bad = fs::temp_directory_path() /
                       fmt::format("robosched_exit_codes_{}.yaml", static_cast<long>(::getpid()));
  std::ofstream(bad) << "name: [unclosed\n";
  const CliRun r = Cli("run " + bad.string());
  fs::remove(bad);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
}

}  // namespace
