# robosched::scheduler: processes, status (Eq. 1/2), the kernel and scheduling policies.
# Pure logic: no clock, no planning or physics libraries.
robosched_add_library(scheduler
  src/kernel.cpp
  src/policy.cpp
  src/status.cpp
)
target_link_libraries(robosched_scheduler PUBLIC robosched::behaviors)
