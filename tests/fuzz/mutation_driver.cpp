// The seeded mutation loop: `./robosched fuzz` uses it when no clang with libFuzzer is found.
// It runs one target on mutations of its corpus for a bounded time, with a portable seeded
// generator (robosched::SplitMixRandom: the splitmix64 sequence, choices by Next() % n), so the
// same seed tries the same inputs in the same order.
//
//   robosched_fuzz_mutate TARGET SECONDS SEED FINDINGS_DIR CORPUS_DIR...
//
// An exception other than the target's documented input error is a finding: its input goes to
// FINDINGS_DIR/crash-<n> and the loop goes on. A crash (signal) or an input that runs longer
// than 10 s saves its input as crash-<n> or timeout-<n> from the signal handler and ends the
// run. Prints "execs N" and "findings N"; exit 1 when there were findings.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "robosched/common/random.hpp"
#include "targets.hpp"

namespace {

namespace fs = std::filesystem;
using robosched::fuzz::Target;

constexpr unsigned kHangSeconds = 10;

// Tokens the text formats are made of; inserting them reaches deeper than random bytes.
const char* const kTokens[] = {
    "\n",
    ": ",
    "- ",
    "{",
    "}",
    "[",
    "]",
    ",",
    "\"",
    "'",
    "<",
    ">",
    "/>",
    "</",
    "=\"",
    "0",
    "-1",
    "1e999",
    "nan",
    "inf",
    "1.5",
    "-0",
    "null",
    "true",
    "18446744073709551616",
    "9223372036854775807",
    "&",
    "*a",
    "&a ",
    "!!str",
    "<link name=\"l\"/>",
    "<joint",
    "\t",
    "#",
    "\\u0000",
};

std::string Mutate(const std::string& input, const std::vector<std::string>& corpus,
                   std::size_t max_len, robosched::SplitMixRandom& rng) {
  std::string s = input;
  const std::size_t rounds = 1 + rng.BelowByModulo(4);
  for (std::size_t r = 0; r < rounds; ++r) {
    const std::size_t pos = s.empty() ? 0 : rng.BelowByModulo(s.size() + 1);
    switch (rng.BelowByModulo(7)) {
      case 0:  // flip a bit
        if (!s.empty()) s[pos % s.size()] ^= static_cast<char>(1u << rng.BelowByModulo(8));
        break;
      case 1:  // a random byte
        s.insert(pos, 1, static_cast<char>(rng.BelowByModulo(256)));
        break;
      case 2:  // erase a run
        if (!s.empty()) s.erase(pos % s.size(), 1 + rng.BelowByModulo(16));
        break;
      case 3:  // a token
        s.insert(pos, kTokens[rng.BelowByModulo(sizeof(kTokens) / sizeof(kTokens[0]))]);
        break;
      case 4: {  // duplicate a run (nesting, repetition)
        if (s.empty()) break;
        const std::size_t from = rng.BelowByModulo(s.size());
        const std::string run = s.substr(from, 1 + rng.BelowByModulo(64));
        for (std::size_t k = 1 + rng.BelowByModulo(8); k > 0; --k) s.insert(pos, run);
        break;
      }
      case 5: {  // splice in a piece of another corpus input
        const std::string& other = corpus[rng.BelowByModulo(corpus.size())];
        if (other.empty()) break;
        const std::size_t from = rng.BelowByModulo(other.size());
        s.insert(pos, other.substr(from, 1 + rng.BelowByModulo(256)));
        break;
      }
      default:  // overwrite a digit
        if (!s.empty()) s[pos % s.size()] = static_cast<char>('0' + rng.BelowByModulo(10));
        break;
    }
  }
  if (s.size() > max_len) s.resize(max_len);
  return s;
}

// What the signal handlers save: the input being run.
std::string g_current;
char g_crash_path[4096];
char g_timeout_path[4096];

void SaveCurrent(const char* path) {
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < g_current.size()) {
    const ssize_t n = ::write(fd, g_current.data() + done, g_current.size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
}

void OnCrash(int signal) {
  SaveCurrent(g_crash_path);
  const char msg[] = "robosched fuzz: crash, input saved\n";
  [[maybe_unused]] const ssize_t n = ::write(2, msg, sizeof(msg) - 1);
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

void OnHang(int) {
  SaveCurrent(g_timeout_path);
  const char msg[] = "robosched fuzz: an input ran longer than 10 s, input saved\n";
  [[maybe_unused]] const ssize_t n = ::write(2, msg, sizeof(msg) - 1);
  ::_exit(1);
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr,
                 "usage: robosched_fuzz_mutate TARGET SECONDS SEED FINDINGS_DIR CORPUS_DIR...\n");
    return 2;
  }
  const Target* target = nullptr;
  for (const Target& t : robosched::fuzz::Targets()) {
    if (std::strcmp(t.name, argv[1]) == 0) target = &t;
  }
  if (!target) {
    std::fprintf(stderr, "robosched_fuzz_mutate: unknown target '%s'\n", argv[1]);
    return 2;
  }
  const long seconds = std::strtol(argv[2], nullptr, 10);
  const std::uint64_t seed = std::strtoull(argv[3], nullptr, 10);
  const fs::path findings = argv[4];
  fs::create_directories(findings);
  std::vector<std::string> corpus;
  for (int i = 5; i < argc; ++i) {
    if (!fs::is_directory(argv[i])) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(argv[i])) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());  // the seed alone decides the order
    for (const fs::path& f : files) corpus.push_back(ReadBytes(f));
  }
  if (corpus.empty()) corpus.emplace_back();

  const std::string stem = (findings / ("crash-" + std::to_string(seed))).string();
  const std::string hang = (findings / ("timeout-" + std::to_string(seed))).string();
  std::snprintf(g_crash_path, sizeof(g_crash_path), "%s", stem.c_str());
  std::snprintf(g_timeout_path, sizeof(g_timeout_path), "%s", hang.c_str());
  for (int s : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) std::signal(s, OnCrash);
  std::signal(SIGALRM, OnHang);

  robosched::SplitMixRandom rng(seed);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  std::uint64_t execs = 0, found = 0;
  std::size_t next = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    // Every corpus input once as it is, then mutations of randomly chosen ones.
    g_current = next < corpus.size() ? corpus[next++]
                                     : Mutate(corpus[rng.BelowByModulo(corpus.size())], corpus,
                                              target->max_len, rng);
    ::alarm(kHangSeconds);
    try {
      target->run(g_current);
    } catch (const std::exception& e) {
      ++found;
      const fs::path path =
          findings / ("crash-" + std::to_string(seed) + "-" + std::to_string(found));
      std::ofstream(path, std::ios::binary) << g_current;
      std::fprintf(stderr, "robosched fuzz %s: unexpected exception: %s\n  reproducer: %s\n",
                   target->name, e.what(), path.c_str());
    }
    ::alarm(0);
    ++execs;
  }
  std::printf("execs %llu\nfindings %llu\n", static_cast<unsigned long long>(execs),
              static_cast<unsigned long long>(found));
  return found > 0 ? 1 : 0;
}
