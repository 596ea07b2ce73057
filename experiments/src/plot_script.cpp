#include "plot_script.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace robosched::cli {
namespace {

/// Appends `s` to `cmd` as one single-quoted shell word.
void AppendQuoted(std::string& cmd, const std::string& s) {
  if (!cmd.empty()) cmd.push_back(' ');
  cmd.push_back('\'');
  for (char c : s) {
    if (c == '\'') {
      cmd.append("'\\''");
    } else {
      cmd.push_back(c);
    }
  }
  cmd.push_back('\'');
}

}  // namespace

std::string ExperimentsDir() {
  if (const char* env = std::getenv("ROBOSCHED_EXPERIMENTS_DIR")) return env;
  return ROBOSCHED_EXPERIMENTS_DIR;
}

void RunPlotScript(const std::string& script, const std::vector<std::string>& args,
                   const std::string& png) {
  const char* py_env = std::getenv("ROBOSCHED_PYTHON");
  const std::string python = py_env ? py_env : "/usr/bin/python3";
  std::string cmd;
  AppendQuoted(cmd, python);
  AppendQuoted(cmd, (std::filesystem::path(ExperimentsDir()) / script).string());
  for (const auto& a : args) AppendQuoted(cmd, a);
  const int status = std::system(cmd.c_str());
  const int rc = status >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : status;
  if (rc != 0) {
    throw std::runtime_error(fmt::format(
        "plot '{}' could not be made (`{}` exited with {}); it needs python3 with matplotlib "
        "(Debian: python3-matplotlib; set ROBOSCHED_PYTHON to another interpreter). The other "
        "outputs were written.",
        png, cmd, rc));
  }
}

}  // namespace robosched::cli
