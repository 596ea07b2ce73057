#pragma once
/// @file open_driver.hpp
/// Opens a robot driver from a command-line spec:
///  - `tcp://HOST:PORT[?timeout_ms=N]`: the TCP driver (tcp_driver.hpp, docs/protocol.md);
///  - `plugin:PATH.so[?CONFIG]`: a shared-library plugin (docs/drivers.md). The library is
///    opened with dlopen(RTLD_NOW | RTLD_LOCAL), must export `robosched_driver_abi` returning
///    kDriverAbiVersion and `robosched_create_driver`, which gets CONFIG ("" if none). The
///    library stays loaded as long as the returned driver lives.

#include <memory>
#include <string>

#include "robosched/sim/robot_interface.hpp"

namespace robosched::drivers {

/// Throws std::invalid_argument for a malformed spec (naming the accepted forms) and
/// std::runtime_error when a plugin cannot be loaded (missing file, missing symbol, ABI
/// mismatch, null driver), saying which.
std::unique_ptr<RobotDriver> OpenDriver(const std::string& spec);

}  // namespace robosched::drivers
