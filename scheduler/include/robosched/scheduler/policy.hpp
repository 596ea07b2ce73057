#pragma once
/// @file policy.hpp
/// Scheduling policies: PS, non-preemptive PS, SJF, SRTF, RR(q) and FCFS behind one interface.
///
/// Tie rule (all policies): the policy's key first; then the currently active process (a tie
/// never causes a switch); then the earlier ready-queue stamp; then the lower process id.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "robosched/scheduler/status.hpp"

namespace robosched {

/// What a policy sees of one runnable process (Eq. (2) holds for it).
struct Candidate {
  ProcessId id = kNoProcess;
  int priority = 0;               ///< Lower number = higher priority.
  std::int64_t remaining_ns = 0;  ///< Remaining nominal trajectory time (SJF/SRTF job length).
  std::uint64_t queue_stamp = 0;  ///< Order of entering the ready queue (FIFO position).
};

/// The decision input at one instant.
struct SchedulingInput {
  std::span<const Candidate> runnable;  ///< Includes the active process if it can continue.
  ProcessId active = kNoProcess;        ///< The active process, kNoProcess if none.
  bool slice_expired = false;           ///< RR: the active process used up its quantum.
};

/// What a policy ranks the runnable processes by. A policy with a rank key chooses the
/// minimum of (key, the active process first, queue stamp, id) among the runnable processes,
/// or keeps the active process: so among the processes that are not active it can only choose
/// the least by (key, queue stamp, id), and a caller that keeps them ordered by it may hand
/// Select just that one besides the active process, with the same choice as among all.
enum class RankKey {
  kAll,        ///< No such key: Select must see every runnable process.
  kStamp,      ///< The queue stamp alone (FCFS, RR).
  kPriority,   ///< Candidate::priority (PS, PS-NP).
  kRemaining,  ///< Candidate::remaining_ns (SJF, SRTF).
};

/// One scheduling policy. Immutable after construction; Select is const and thread-safe.
class SchedulingPolicy {
 public:
  virtual ~SchedulingPolicy() = default;

  /// See RankKey. Default: kAll.
  virtual RankKey rank_key() const { return RankKey::kAll; }

  /// Returns the process to be active now, or kNoProcess when nothing can run. Checks that
  /// the choice is a runnable process.
  ProcessId Select(const SchedulingInput& in) const;

  /// True when the policy may withdraw the arm from an active process that could continue.
  virtual bool preemptive() const = 0;
  /// The time slice in nanoseconds for round robin, nullopt otherwise.
  virtual std::optional<std::int64_t> quantum_ns() const { return std::nullopt; }
  /// Short name as the paper writes it: "PS", "SJF", "RR(20)", ...
  virtual std::string name() const = 0;

 protected:
  virtual ProcessId DoSelect(const SchedulingInput& in) const = 0;
};

/// Known policy names for the CLI and scenario files.
inline constexpr const char* kPolicyNames[] = {"ps", "ps-np", "sjf", "srtf", "rr", "fcfs"};

/// Creates a policy by name ("ps", "ps-np", "sjf", "srtf", "rr", "fcfs"); rr needs a
/// quantum > 0 in seconds. Throws std::invalid_argument on an unknown name or bad quantum.
std::unique_ptr<SchedulingPolicy> MakePolicy(const std::string& name, double quantum_s = 0.0);

}  // namespace robosched
