// Driver plugins that OpenDriver must refuse, one per define: BAD_PLUGIN_NO_SYMBOLS (a shared
// library that is no plugin), BAD_PLUGIN_ABI_MISMATCH (built for another ABI),
// BAD_PLUGIN_NULL_DRIVER (creates no driver).
#include "robosched/sim/robot_interface.hpp"

#if defined(BAD_PLUGIN_NO_SYMBOLS)
extern "C" __attribute__((visibility("default"))) int not_a_robosched_plugin() { return 1; }
#elif defined(BAD_PLUGIN_ABI_MISMATCH)
extern "C" __attribute__((visibility("default"))) int robosched_driver_abi() {
  return robosched::kDriverAbiVersion + 98;
}
extern "C" __attribute__((visibility("default"))) robosched::RobotDriver* robosched_create_driver(
    const char*) {
  return nullptr;
}
#elif defined(BAD_PLUGIN_NULL_DRIVER)
extern "C" __attribute__((visibility("default"))) int robosched_driver_abi() {
  return robosched::kDriverAbiVersion;
}
extern "C" __attribute__((visibility("default"))) robosched::RobotDriver* robosched_create_driver(
    const char*) {
  return nullptr;
}
#endif
