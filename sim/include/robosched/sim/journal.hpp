#pragma once
/// @file journal.hpp
/// The execution journal: an append-only file, one JSON object per line, flushed to disk after
/// every entry, that records what the coordinator sent to the robot and what the robot answered,
/// each with its coordinator time. A restarted robosched replays it: the coordinator runs again
/// from the start, the journal answers for the robot until it runs out, and then the live robot
/// takes over where it stands, so no completed action is repeated (docs/executor.md).

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "robosched/sim/robot_interface.hpp"
#include "robosched/sim/sim_time.hpp"

namespace robosched {

/// Bad journal content or a journal of another run; the message names file and line.
struct JournalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The first line: which run the journal belongs to.
struct JournalHeader {
  int version = 1;
  std::string run;          ///< Fingerprint of the scenario file bytes and the run options (hex).
  std::string description;  ///< Human-readable: scenario path, scheduler, quantum, driver.
};

/// One line after the header. Copyable value.
struct JournalEntry {
  enum class Kind {
    kSession,     ///< A connection to the robot opened (robot name in `note`).
    kSent,        ///< Command `command` went to the robot as wire command `wire`, starting at
                  ///< `base_ns` into the command with `base_gripper` gripper steps already done.
    kDone,        ///< Command `command` completed.
    kStopped,     ///< Command `command` was halted after `event.progress_ns` (or completed first).
    kFault,       ///< The robot failed (`event`); the run stopped there.
    kPerception,  ///< An object was seen or vanished (`event`).
  };
  Kind kind = Kind::kSent;
  SimTime time;
  std::uint64_t command = 0;
  std::uint64_t wire = 0;
  std::int64_t base_ns = 0;
  std::size_t base_gripper = 0;
  std::string label;     ///< kSent: the command's label (checked on replay).
  RobotEvent event;      ///< kStopped, kFault, kPerception (progress relative to the command).
  std::string note;      ///< kSession: the robot's name.
  std::size_t line = 0;  ///< Where it was read (1-based), 0 when written.
};

/// A journal as read back.
struct JournalContents {
  JournalHeader header;
  std::vector<JournalEntry> entries;
  /// The last line was cut short (robosched was killed while writing it) and is ignored.
  bool truncated_tail = false;
};

/// Reads `path`. Throws JournalError (with "path:line: what was expected") on anything but a
/// well-formed journal; a last line without its newline is ignored and reported as truncated.
JournalContents ReadJournal(const std::string& path);

/// Appends entries to a journal; each Write is flushed to the operating system before it
/// returns, so a killed robosched loses nothing (a power loss may lose the last entries: the
/// robot's greeting then still says where the interrupted command stands).
class JournalWriter {
 public:
  /// Creates `path` with `header` as its first line, or, with `append`, opens an existing
  /// journal to add to it (dropping a truncated last line first). Throws JournalError.
  JournalWriter(const std::string& path, const JournalHeader& header, bool append);
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  void Write(const JournalEntry& entry);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// 64-bit FNV-1a of `bytes` as 16 hex digits (a run fingerprint; not a security hash).
std::string Fingerprint(const std::string& bytes);

}  // namespace robosched
