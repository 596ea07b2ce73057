// Replays the committed fuzz corpus (tests/fuzz/corpus/TARGET/) and the reproducers of fixed
// findings (tests/fuzz/regressions/TARGET/) through the same targets as `./robosched fuzz`,
// without libFuzzer: no input may make a parser throw anything but its documented input error
// or break a promise checked by the target. Seeds named ok_* must parse, bad_* must be refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "targets.hpp"

namespace robosched::fuzz {

// Readable names in gtest's messages.
void PrintTo(const Target& target, std::ostream* os) { *os << target.name; }
void PrintTo(Outcome outcome, std::ostream* os) {
  *os << (outcome == Outcome::kAccepted ? "accepted" : "refused");
}

namespace {

namespace fs = std::filesystem;

const fs::path kFuzzDir = fs::path(ROBOSCHED_SOURCE_DIR) / "tests" / "fuzz";

/// Regular files of `dir` in name order (none when it does not exist).
std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

class CorpusReplay : public testing::TestWithParam<Target> {};

TEST_P(CorpusReplay, SeedsParseOrAreRefusedAsNamed) {
  const Target& target = GetParam();
  const std::vector<fs::path> seeds = FilesIn(kFuzzDir / "corpus" / target.name);
  int ok_seeds = 0, bad_seeds = 0;
  for (const fs::path& seed : seeds) {
    SCOPED_TRACE(seed.string());
    const std::string name = seed.filename().string();
    const std::string bytes = ReadBytes(seed);
    EXPECT_LE(bytes.size(), target.max_len) << "a seed longer than the fuzzer's -max_len";
    Outcome outcome = Outcome::kRefused;
    EXPECT_NO_THROW(outcome = target.run(bytes));
    if (StartsWith(name, "ok_")) {
      ++ok_seeds;
      EXPECT_EQ(outcome, Outcome::kAccepted) << "a valid seed is refused";
    } else if (StartsWith(name, "bad_")) {
      ++bad_seeds;
      EXPECT_EQ(outcome, Outcome::kRefused) << "a malformed seed is accepted";
    }
  }
  EXPECT_GE(ok_seeds, 1) << "no valid seed (ok_*) for " << target.name;
  EXPECT_GE(bad_seeds, 1) << "no malformed seed (bad_*) for " << target.name;
}

TEST_P(CorpusReplay, FixedFindingsStayFixed) {
  const Target& target = GetParam();
  for (const fs::path& input : FilesIn(kFuzzDir / "regressions" / target.name)) {
    SCOPED_TRACE(input.string());
    EXPECT_NO_THROW(target.run(ReadBytes(input)));
  }
}

INSTANTIATE_TEST_SUITE_P(FuzzCorpus, CorpusReplay, testing::ValuesIn(Targets()),
                         [](const testing::TestParamInfo<Target>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace robosched::fuzz
