#include "robosched/sim/robot_interface.hpp"

namespace robosched {

const char* ToString(FaultKind kind) {
  switch (kind) {
    case FaultKind::kNone:
      return "none";
    case FaultKind::kMotion:
      return "motion";
    case FaultKind::kGrasp:
      return "grasp";
    case FaultKind::kEStop:
      return "estop";
    case FaultKind::kTimeout:
      return "timeout";
    case FaultKind::kDisconnect:
      return "disconnect";
    case FaultKind::kProtocol:
      return "protocol";
  }
  return "?";
}

}  // namespace robosched
