// Fuzz target: execution journals through ReadJournal (docs/executor.md, "The journal"). The
// reader takes a path, so each input is written to one scratch file per process first.
#include "robosched/sim/journal.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "targets.hpp"

namespace robosched::fuzz {

namespace {

/// A scratch file in the temporary folder, removed at exit.
class ScratchFile {
 public:
  ScratchFile()
      : path_((std::filesystem::temp_directory_path() /
               ("robosched-fuzz-journal-" + std::to_string(::getpid()) + ".jsonl"))
                  .string()) {}
  ~ScratchFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  const std::string& Write(std::string_view bytes) const {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) BrokenPromise("journal", "cannot write the scratch file");
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    if (std::fclose(f) != 0 || !ok) BrokenPromise("journal", "cannot write the scratch file");
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace

Outcome FuzzJournal(std::string_view bytes) {
  static const ScratchFile scratch;
  const std::string& path = scratch.Write(bytes);
  JournalContents contents;
  try {
    contents = ReadJournal(path);
  } catch (const JournalError&) {
    return Outcome::kRefused;
  }
  // journal.hpp: entries keep the (1-based) line they were read from, after the header.
  std::size_t previous = 1;
  for (const JournalEntry& e : contents.entries) {
    if (e.line <= previous) BrokenPromise("journal", "entry lines are not increasing");
    previous = e.line;
  }
  return Outcome::kAccepted;
}

}  // namespace robosched::fuzz
