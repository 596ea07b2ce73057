// -q/-v on every command of the robosched executable, and progress on stderr: every command
// CLI11 knows (read from the help, so a new command is covered without naming it here) takes
// both flags; -q silences progress, notes and warnings; -v adds detail; plain progress lines
// come periodically when stderr is not a terminal; stdout is the same at every level.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kSrc = ROBOSCHED_SOURCE_DIR;

struct CliRun {
  int code;
  std::string out, err;
};

/// robosched ARGS with `env` (VAR=VALUE ...) in front; stdout and stderr to files (not a tty).
CliRun Cli(const std::string& args, const std::string& env = "") {
  const fs::path base = fs::temp_directory_path() /
                        fmt::format("robosched_verbosity_{}", static_cast<long>(::getpid()));
  const std::string out = base.string() + ".out", err = base.string() + ".err";
  const std::string cmd =
      fmt::format("{} {} {} > {} 2> {} < /dev/null", env, ROBOSCHED_CLI, args, out, err);
  const int status = std::system(cmd.c_str());
  CliRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, robosched::testing::ReadText(out),
           robosched::testing::ReadText(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::size_t CountStarting(const std::string& text, const std::string& prefix) {
  const auto lines = Lines(text);
  return static_cast<std::size_t>(std::count_if(
      lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(prefix, 0) == 0; }));
}

/// The names listed under "Subcommands:" in a --help text (CLI11: "  NAME   description").
std::vector<std::string> Subcommands(const std::string& help) {
  std::vector<std::string> names;
  bool in = false;
  for (const auto& line : Lines(help)) {
    if (line == "Subcommands:") {
      in = true;
    } else if (in && line.empty()) {
      break;
    } else if (in && line.size() > 2 && line[0] == ' ' && line[2] != ' ') {
      names.push_back(line.substr(2, line.find(' ', 2) - 2));
    }
  }
  return names;
}

/// Every command path ("run", "plot gantt", ...), the root ("") first.
std::vector<std::string> AllCommands() {
  std::vector<std::string> all = {""};
  for (std::size_t i = 0; i < all.size(); ++i) {
    const CliRun help = Cli(all[i] + " --help");
    EXPECT_EQ(help.code, 0) << all[i] << ": " << help.err;
    for (const auto& name : Subcommands(help.out))
      all.push_back(all[i].empty() ? name : all[i] + " " + name);
  }
  return all;
}

std::string Paper() { return kSrc + "/experiments/scenarios/paper_setting1.yaml"; }

TEST(VerbosityCli, EveryCommandTakesQuietAndVerbose) {
  const std::vector<std::string> commands = AllCommands();
  // The walk found the command tree (not an empty list that would pass anything).
  for (const char* known : {"run", "validate", "sweep", "execute", "plot", "plot gantt"}) {
    EXPECT_NE(std::find(commands.begin(), commands.end(), known), commands.end()) << known;
  }
  ASSERT_GE(commands.size(), 15u);
  for (const auto& c : commands) {
    const CliRun help = Cli(c + " --help");
    EXPECT_NE(help.out.find("-q,--quiet"), std::string::npos) << "'" << c << "' has no -q";
    EXPECT_NE(help.out.find("-v,--verbose"), std::string::npos) << "'" << c << "' has no -v";
    // Both reach the command (an unknown flag would be "not expected"), and exclude each other.
    const CliRun both = Cli(c + " -q -v");
    EXPECT_EQ(both.code, 2) << c;
    EXPECT_NE(both.err.find("-q and -v exclude each other"), std::string::npos)
        << "'" << c << "': " << both.err;
  }
}

/// A two-joint robot whose two links name visual meshes that do not exist.
std::string GhostUrdf(const robosched::testing::TempDir& dir) {
  const std::string limit =
      R"(<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>)";
  return dir.Write(
      "ghost.urdf",
      R"(<robot name="ghost"><link name="base"/>)"
      R"(<link name="a"><visual><geometry><mesh filename="gone_a.dae"/></geometry></visual></link>)"
      R"(<link name="b"><visual><geometry><mesh filename="gone_b.dae"/></geometry></visual></link>)"
      R"(<joint name="j1" type="revolute"><parent link="base"/><child link="a"/>)" +
          limit +
          R"(</joint><joint name="j2" type="revolute"><parent link="a"/><child link="b"/>)"
          R"(<origin xyz="0 0 0.1"/>)" +
          limit + "</joint></robot>");
}

TEST(VerbosityCli, MissingVisualMeshesAreOneWarningSilencedByQuiet) {
  const robosched::testing::TempDir dir;
  const std::string urdf = GhostUrdf(dir);
  const CliRun normal = Cli("robot " + urdf);
  ASSERT_EQ(normal.code, 0) << normal.err;
  EXPECT_EQ(Lines(normal.err).size(), 1u) << normal.err;
  EXPECT_NE(normal.err.find("robosched: warning: "), std::string::npos) << normal.err;
  EXPECT_NE(normal.err.find("2 visual meshes not found"), std::string::npos) << normal.err;
  EXPECT_NE(normal.err.find("-v lists them"), std::string::npos) << normal.err;
  const CliRun verbose = Cli("robot " + urdf + " -v");
  EXPECT_EQ(CountStarting(verbose.err, "robosched: warning: "), 3u) << verbose.err;
  EXPECT_NE(verbose.err.find("gone_a.dae"), std::string::npos) << verbose.err;
  EXPECT_NE(verbose.err.find("gone_b.dae"), std::string::npos) << verbose.err;
  const CliRun quiet = Cli("robot " + urdf + " -q");
  EXPECT_EQ(quiet.code, 0);
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(normal.out, verbose.out);
  EXPECT_EQ(normal.out, quiet.out);
  EXPECT_NE(normal.out.find("j2"), std::string::npos) << normal.out;
}

TEST(VerbosityCli, QuietSilencesNotesAndProgress) {
  // Physics notes of run, and progress even at a period that would print many lines.
  const std::string preempt = kSrc + "/experiments/scenarios/examples/02_pick_place_preempt.yaml";
  const CliRun normal = Cli("run " + preempt + " --physics");
  ASSERT_EQ(normal.code, 0) << normal.err;
  EXPECT_NE(normal.err.find("placements,"), std::string::npos) << normal.err;
  const CliRun quiet = Cli("run " + preempt + " --physics -q");
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(quiet.out, normal.out);
  const CliRun validate = Cli("validate " + Paper() + " --scheduler rr --quantum 20 -q",
                              "ROBOSCHED_PROGRESS_INTERVAL=0.001");
  EXPECT_EQ(validate.code, 0) << validate.err;
  EXPECT_EQ(validate.err, "");
  const CliRun table = Cli("table -q", "ROBOSCHED_PROGRESS_INTERVAL=0.001");
  EXPECT_EQ(table.code, 0);
  EXPECT_EQ(table.err, "");
}

TEST(VerbosityCli, LongValidateGivesPeriodicPlainLinesAndTheSameStdout) {
  const std::string args = "validate " + Paper() + " --scheduler rr --quantum 5";
  // Exit code 1: some motions of this schedule fail; the report is complete all the same.
  const auto plain_start = std::chrono::steady_clock::now();
  const CliRun plain = Cli(args);  // the default period (10 s) is longer than this run
  const double plain_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - plain_start).count();
  ASSERT_EQ(plain.code, 1) << plain.err;
  // (Under the sanitizers the run can take longer than the period: then it reports progress.)
  if (plain_seconds < 10.0) {
    EXPECT_EQ(plain.err, "");
  }
  constexpr double kPeriod = 0.02;
  const auto start = std::chrono::steady_clock::now();
  const CliRun progress = Cli(args, fmt::format("ROBOSCHED_PROGRESS_INTERVAL={}", kPeriod));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(progress.code, 1) << progress.err;
  EXPECT_EQ(progress.err.find('\r'), std::string::npos) << "not a terminal: plain lines";
  const std::string prefix = "robosched: validate paper_setting1: ";
  std::size_t motion_lines = 0;
  for (const auto& line : Lines(progress.err)) {
    EXPECT_EQ(line.rfind(prefix, 0), 0u) << line;
    if (line.find(" motions (") != std::string::npos) {
      ++motion_lines;
      EXPECT_NE(line.find("motions/s, ETA "), std::string::npos) << line;
    }
  }
  EXPECT_GE(motion_lines, 2u) << progress.err;
  // At most one line per period (and the closing line).
  EXPECT_LE(static_cast<double>(motion_lines), seconds / kPeriod + 1.0) << progress.err;
  const std::size_t header = plain.out.find(" motions)\n");
  ASSERT_NE(header, std::string::npos) << plain.out.substr(0, 200);
  const std::string count =
      plain.out.substr(plain.out.rfind('(', header) + 1, header - plain.out.rfind('(', header) - 1);
  EXPECT_EQ(CountStarting(progress.err, prefix + count + " motions in "), 1u) << progress.err;
  // -v: one line per motion; stdout the same bytes at every level.
  const CliRun verbose = Cli(args + " -v");
  ASSERT_EQ(verbose.code, 1);
  EXPECT_EQ(std::to_string(CountStarting(verbose.err, "robosched: motion ")), count)
      << verbose.err.substr(0, 400);
  EXPECT_GT(std::stoul(count), 100u);
  const CliRun quiet = Cli(args + " -q");
  EXPECT_EQ(quiet.code, 1);
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(plain.out, progress.out);
  EXPECT_EQ(plain.out, verbose.out);
  EXPECT_EQ(plain.out, quiet.out);
}

}  // namespace
