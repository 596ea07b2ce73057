// execute: run a validated schedule on a robot through a driver (docs/executor.md).
#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "plot_script.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/drivers/open_driver.hpp"
#include "robosched/planning/robot_model.hpp"
#include "robosched/sim/journal.hpp"
#include "robosched/sim/realtime_robot.hpp"
#include "robosched/sim/robot_motion.hpp"
#include "robosched/sim/simulator.hpp"
#include "robosched/sim/validation.hpp"

namespace robosched::cli {
namespace {

std::chrono::milliseconds Millis(double seconds) {
  return std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(seconds * 1000.0)));
}

/// The --trace file, written as the run goes (docs/executor.md, "The trace"): created (or
/// emptied) with the CSV header, then one complete line per event, each handed to the
/// operating system with one write before the coordinator goes on, so a kill or a crash leaves
/// every event traced so far. When the run ends (completed, stuck or stopped by a fault), the
/// file is replaced at once (written beside it, then renamed) by the whole trace in time order,
/// exactly what `run --trace` writes.
class LiveTrace {
 public:
  explicit LiveTrace(std::string path) : path_(std::move(path)) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) Fail("cannot create");
    Write(TraceToCsv({}));
  }
  ~LiveTrace() {
    if (fd_ >= 0) ::close(fd_);
  }
  LiveTrace(const LiveTrace&) = delete;
  LiveTrace& operator=(const LiveTrace&) = delete;

  void Add(const TraceEvent& e) {
    const std::string csv = TraceToCsv({e});
    Write(csv.substr(csv.find('\n') + 1));  // the event's line, without the header
  }

  /// Replaces the file by `trace` in time order (the run's final trace).
  void Finish(const std::vector<TraceEvent>& trace) {
    ::close(fd_);
    fd_ = -1;
    const std::string tmp = path_ + ".tmp";
    learning::WriteTextFile(tmp, TraceToCsv(trace));
    std::error_code ec;
    std::filesystem::rename(tmp, path_, ec);
    if (ec) {
      throw std::runtime_error(
          fmt::format("cannot replace the trace {} by {}: {}", path_, tmp, ec.message()));
    }
  }

 private:
  [[noreturn]] void Fail(const char* what) const {
    throw std::runtime_error(
        fmt::format("{} the trace file {}: {}", what, path_, std::strerror(errno)));
  }
  void Write(const std::string& bytes) {
    std::size_t at = 0;
    while (at < bytes.size()) {
      const ::ssize_t n = ::write(fd_, bytes.data() + at, bytes.size() - at);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) Fail("cannot write");
      at += static_cast<std::size_t>(n);
    }
  }

  std::string path_;
  int fd_ = -1;
};

struct ExecuteArgs {
  static constexpr const char* kHelp =
      "Execute a scenario on a robot through a driver: validate the schedule first (as "
      "`validate`), then run the same coordinator on the wall clock, printing the same trace as "
      "simulation (not with -q). Exit code 0 completed, 1 validation failed (nothing moved), 2 "
      "bad input, 3 stuck, 4 a robot fault stopped the run (run the same command with the same "
      "--journal to continue).";
  ScheduleArgs schedule;
  std::string driver, journal, trace;
  double time_scale = 1.0;
  double connect_timeout_s = 3.0, answer_timeout_s = 3.0, reconnect_delay_s = 0.2;
  int reconnect_attempts = 5;
  bool force = false;
};

/// Step 1: the schedule as simulation sees it, checked on the robot model. Throws the exit
/// code when it does not complete or fails validation (without --force).
void CheckSchedule(const ExecuteArgs& a, const Schedule& schedule) {
  const Scenario& sc = schedule.scenario;
  SimOptions dry;
  dry.record_motions = true;
  dry.motion = schedule.timed.get();
  const std::string label = fmt::format("execute {}: validation", sc.name);
  const RunResult plan = SimulateWithProgress(label, sc, *schedule.policy, dry);
  if (plan.outcome != RunOutcome::kCompleted) {
    for (const auto& line : plan.report) fmt::print(stderr, "robosched: {}\n", line);
    fmt::print(stderr,
               "robosched: refusing to execute: the schedule does not complete in simulation\n");
    throw CLI::RuntimeError(kExitStuck);
  }
  ValidationOptions vo;
  vo.extra_obstacles = schedule.obstacles;
  const ValidationReport report = ValidateWithProgress(label, sc, plan, schedule.robot, vo);
  const std::string summary = fmt::format(
      "validation: {} motions, {} ok, {} replanned, {} failed: {}", report.motions.size(),
      report.ok, report.replanned, report.failed, report.passed() ? "PASSED" : "FAILED");
  if (report.passed()) {
    Note(summary);
    return;
  }
  fmt::print(stderr, "robosched: {}\n", summary);
  for (const auto& m : report.motions) {
    if (m.status == MotionStatus::kFailed) {
      fmt::print(stderr, "robosched:   motion {} ({} of {}) at {:.3f} s: {}\n", m.index,
                 MotionKindName(m.kind), m.process, m.start_s, m.reason);
    }
  }
  if (!a.force) {
    fmt::print(stderr,
               "robosched: refusing to execute a schedule that failed validation (--force "
               "executes it anyway)\n");
    throw CLI::RuntimeError(kExitValidationFailed);
  }
  Warn("executing despite failed validation (--force)");
}

/// Step 2: the journal, a new one or the one of this very run to continue from (its entries
/// go to `replay`); nullptr without --journal.
std::unique_ptr<JournalWriter> OpenJournal(const ExecuteArgs& a, const Schedule& schedule,
                                           std::vector<JournalEntry>* replay) {
  if (a.journal.empty()) return nullptr;
  const Scenario& sc = schedule.scenario;
  const std::string& scenario = a.schedule.scenario;
  const std::string& motion = a.schedule.motion;
  JournalHeader header;
  header.run = RunFingerprint(a.schedule, schedule);
  header.description = fmt::format("{} scheduler={} quantum={} s motion={} driver={}", scenario,
                                   sc.scheduler, sc.quantum_s, motion, a.driver);
  const bool resume = std::filesystem::exists(a.journal);
  if (resume) {
    JournalContents old = ReadJournal(a.journal);
    if (old.header.run != header.run) {
      throw std::runtime_error(
          fmt::format("--journal {} belongs to another run ({}); this run is {} (use a new "
                      "journal file)",
                      a.journal, old.header.description, header.description));
    }
    if (old.truncated_tail)
      Warn(fmt::format("{}: its last line was cut short and is ignored", a.journal));
    *replay = std::move(old.entries);
    Note(fmt::format("continuing from {} ({} entries)", a.journal, replay->size()));
  }
  return std::make_unique<JournalWriter>(a.journal, header, resume);
}

void RunExecute(const ExecuteArgs& a) {
  const Schedule schedule = LoadSchedule(a.schedule);
  const Scenario& sc = schedule.scenario;
  CheckSchedule(a, schedule);
  std::vector<JournalEntry> replay;
  const std::unique_ptr<JournalWriter> journal = OpenJournal(a, schedule, &replay);

  // 3. The robot, and the same coordinator as in simulation.
  std::unique_ptr<RobotDriver> driver = drivers::OpenDriver(a.driver);
  RealTimeOptions ro;
  ro.time_scale = a.time_scale;
  ro.connect_timeout = Millis(a.connect_timeout_s);
  ro.answer_timeout = Millis(a.answer_timeout_s);
  ro.reconnect_attempts = a.reconnect_attempts;
  ro.reconnect_delay = Millis(a.reconnect_delay_s);
  ro.note = [](const std::string& line) { fmt::print(stderr, "robosched: {}\n", line); };
  RealTimeRobot port(*driver, ro, journal.get(), std::move(replay));
  std::unique_ptr<LiveTrace> trace;
  if (!a.trace.empty()) trace = std::make_unique<LiveTrace>(a.trace);
  SimOptions so;
  so.record_trace = true;
  so.check_invariants = true;
  so.motion = schedule.timed.get();
  const bool print = !Quiet();
  so.on_trace = [print, &trace](const TraceEvent& e) {
    if (trace) trace->Add(e);
    if (print) {
      fmt::print(stderr, "{:>12.3f} {:<16} {:<16} {}\n", e.time.seconds(),
                 e.process.empty() ? "-" : e.process, e.event, e.detail);
    }
  };
  const RunResult r = RunEpisode(sc, *schedule.policy, port, so);
  fmt::print("{}", PrintRun(r, "text"));
  if (trace) {
    trace->Finish(r.trace);
    Detail(fmt::format("wrote trace {}", a.trace));
  }
  if (port.replay_left() > 0) {
    Warn(fmt::format("{} journal entries were not replayed", port.replay_left()));
  }
  if (r.outcome == RunOutcome::kFault) {
    for (const auto& line : r.report) fmt::print(stderr, "robosched: {}\n", line);
    fmt::print(stderr, "robosched: the run stopped on a robot fault; {}\n",
               a.journal.empty()
                   ? "without --journal it cannot be continued"
                   : fmt::format("fix the cause, then run the same command again to continue "
                                 "from {}",
                                 a.journal));
    throw CLI::RuntimeError(kExitRobotFault);
  }
  if (r.outcome != RunOutcome::kCompleted) {
    for (const auto& line : r.report) fmt::print(stderr, "robosched: {}\n", line);
    throw CLI::RuntimeError(kExitStuck);
  }
}

}  // namespace

void RegisterExecuteCommands(CLI::App& app) {
  auto [cmd, a] = AddCommand<ExecuteArgs>(app, "execute", RunExecute);
  AddScheduleOptions(*cmd, a->schedule);
  cmd->add_option("--driver", a->driver,
                  "The robot: tcp://HOST:PORT (the line protocol of docs/protocol.md; connects "
                  "only there) or plugin:PATH.so[?CONFIG] (docs/drivers.md)")
      ->required();
  AddTimeScale(*cmd, a->time_scale, "Coordinator seconds per wall-clock second");
  cmd->add_option("--journal", a->journal,
                  "Append-only journal (JSON lines, flushed per event). If it exists, the run "
                  "continues from it without repeating completed actions");
  cmd->add_option("--trace", a->trace,
                  "Write the event trace as CSV (time_s,process,behavior,event,detail), one "
                  "line per event as it happens (a killed run leaves what happened so far); at "
                  "the end the whole trace in time order. A continued run writes it anew");
  cmd->add_flag("--force", a->force, "Execute even when validation fails");
  AddSeconds(*cmd, "--connect-timeout", a->connect_timeout_s,
             "Per connection attempt, wall seconds");
  AddSeconds(*cmd, "--answer-timeout", a->answer_timeout_s,
             "Longest wait for an answer the robot owes, wall seconds");
  cmd->add_option("--reconnect", a->reconnect_attempts,
                  "Reconnection attempts after a lost connection, and losses of one command "
                  "without progress before the run stops (default 5); a protocol violation is "
                  "not retried")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reconnect-delay", a->reconnect_delay_s,
                  "Between reconnection attempts, wall seconds (default 0.2)")
      ->check(CLI::NonNegativeNumber);
}

}  // namespace robosched::cli
