# robosched::drivers: robot drivers behind robosched/sim/robot_interface.hpp (filled in by the
# drivers work).
