// robosched._core.sweep: a parameter sweep (docs/sweeps.md) run like `robosched sweep`, its rows
// collected in point order. The only file of the module that includes the sweep headers.
#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <string>

#include "robosched/sweep/results.hpp"
#include "robosched/sweep/runner.hpp"
#include "robosched/sweep/sweep.hpp"

namespace py = pybind11;

namespace robosched::python {
namespace {

std::uint64_t ParseCount(const std::string& opt, const std::string& s) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18)
    throw CLI::ValidationError(opt, fmt::format("expected a non-negative integer, got '{}'", s));
  return std::stoull(s);
}

/// Collects the rows; calls `progress(done, total)` (with the GIL) about a hundred times.
class CollectSink final : public sweep::ResultSink {
 public:
  CollectSink(std::uint64_t total, py::object progress)
      : total_(total),
        progress_(std::move(progress)),
        every_(std::max<std::uint64_t>(1, total / 100)) {}
  void Add(const std::string& row) override {
    text_ += row;
    ++done_;
    if (!progress_.is_none() && !error_ && (done_ % every_ == 0 || done_ == total_)) {
      py::gil_scoped_acquire gil;
      try {
        progress_(done_, total_);
      } catch (py::error_already_set&) {
        error_ = std::current_exception();  // raised after the sweep; no more calls
      }
    }
  }
  void Commit() override {}
  std::string& text() { return text_; }
  std::exception_ptr error() const { return error_; }
  /// Drops the callback while holding the GIL (it is a Python object).
  void Release() { progress_ = py::none(); }

 private:
  std::uint64_t total_, done_ = 0;
  py::object progress_;
  std::uint64_t every_;
  std::string text_;
  std::exception_ptr error_;
};

}  // namespace

void RegisterSweep(py::module_& m) {
  m.def(
      "sweep",
      [](const std::string& file, int jobs, const std::optional<std::string>& points,
         py::object progress) {
        const std::string err = CLI::ExistingFile(std::string(file));
        if (!err.empty()) throw CLI::ValidationError("sweep", err);
        if (jobs < 1 || jobs > 4096)
          throw CLI::ValidationError("--jobs",
                                     fmt::format("Value {} not in range 1 to 4096", jobs));
        std::shared_ptr<const sweep::Sweep> s;
        sweep::RunOptions opt;
        {
          py::gil_scoped_release release;
          s = sweep::Sweep::Load(file);
        }
        sweep::Selection& sel = opt.selection;
        sel.to = s->size();
        if (points) {
          const std::size_t colon = points->find(':');
          if (colon == std::string::npos)
            throw CLI::ValidationError("--points", "expected FROM:TO, e.g. 0:1000");
          const std::string a = points->substr(0, colon), b = points->substr(colon + 1);
          sel.from = a.empty() ? 0 : ParseCount("--points", a);
          sel.to = b.empty() ? s->size() : ParseCount("--points", b);
          if (sel.to > s->size()) {
            throw CLI::ValidationError(
                "--points",
                fmt::format("TO {} is beyond the sweep's {} points", sel.to, s->size()));
          }
          if (sel.from >= sel.to) {
            throw CLI::ValidationError(
                "--points", fmt::format("empty range {}: FROM must be below TO", *points));
          }
        }
        opt.jobs = jobs;
        opt.progress = false;
        CollectSink sink(sel.Count(), std::move(progress));
        {
          py::gil_scoped_release release;
          const sweep::MpiSession mpi;
          sweep::RunSweep(*s, opt, &sink, mpi);
        }
        sink.Release();
        if (sink.error()) std::rethrow_exception(sink.error());
        return s->csv_header() + sink.text();
      },
      py::arg("sweep_file"), py::arg("jobs") = 1, py::arg("points") = py::none(),
      py::arg("progress") = py::none(),
      "The sweep's results CSV (header and one row per point, in point order).");
}

}  // namespace robosched::python
