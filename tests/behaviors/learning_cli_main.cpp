// A tiny main for the learning commands alone (the full CLI is experiments/src/main.cpp); used by
// the CLI tests of single-shot learning.
#include <fmt/format.h>

#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"robosched learning commands (test build)"};
  app.require_subcommand(1);
  robosched::cli::RegisterLearningCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    fmt::print(stderr, "robosched: error: {}\n", e.what());
    return 2;
  }
  return 0;
}
