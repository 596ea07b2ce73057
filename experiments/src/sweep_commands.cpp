// sweep, merge, summarize: parameter sweeps over many episodes (docs/sweeps.md).
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <thread>

#include "commands.hpp"
#include "sweep.hpp"
#include "sweep_io.hpp"
#include "sweep_runner.hpp"
#include "sweep_summary.hpp"

namespace robosched::cli {
namespace {

std::uint64_t ParseCount(const std::string& opt, const std::string& s) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18)
    throw CLI::ValidationError(opt, fmt::format("expected a non-negative integer, got '{}'", s));
  return std::stoull(s);
}

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t c = s.find(',', start);
    const std::string part =
        s.substr(start, c == std::string::npos ? std::string::npos : c - start);
    if (!part.empty()) out.push_back(part);
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}

int DefaultJobs() {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
  const unsigned per = local ? std::max(1, std::atoi(local)) : 1;
  return static_cast<int>(std::max(1u, hw / per));
}

}  // namespace

void RegisterSweepCommands(CLI::App& app) {
  // ---- sweep --------------------------------------------------------------------------------
  auto* sw = app.add_subcommand(
      "sweep",
      "Run a parameter sweep (docs/sweeps.md): one row per point, in point order, to a CSV file "
      "or an SQLite database. Under mpirun the points are split across ranks.");
  struct SweepArgs {
    std::string file, output, shard, points;
    int jobs = 0;
    bool resume = false, yes = false, quiet = false;
    std::uint64_t max_points = 100000;
    std::size_t commit_every = 8192;
  };
  auto sa = std::make_shared<SweepArgs>();
  sw->add_option("sweep", sa->file, "Sweep file (YAML)")->required()->check(CLI::ExistingFile);
  sw->add_option("-o,--output", sa->output,
                 "Results: RESULTS.csv (CSV) or RESULTS.sqlite (SQLite database, appendable)")
      ->required();
  sw->add_option("--jobs,-j", sa->jobs,
                 "Worker threads per process (default: the cores, divided among local MPI ranks)")
      ->check(CLI::Range(1, 4096));
  sw->add_flag("--resume", sa->resume,
               "Keep the rows already in RESULTS and run only the missing points");
  sw->add_option("--shard", sa->shard,
                 "i/N: run only the points with index % N == i (job arrays; join with merge)");
  sw->add_option("--points", sa->points,
                 "FROM:TO: run only points FROM <= index < TO (either end may be omitted)");
  sw->add_flag("--yes,-y", sa->yes, "Run even if the sweep has more points than --max-points");
  sw->add_option("--max-points", sa->max_points,
                 "Refuse sweeps with more selected points than this without --yes (default "
                 "100000)");
  sw->add_flag("--quiet,-q", sa->quiet, "No progress on stderr");
  sw->add_option("--commit-every", sa->commit_every,
                 "Commit a batch after this many rows (default 8192), and at least every 0.5 s")
      ->check(CLI::Range(static_cast<std::size_t>(1), static_cast<std::size_t>(1) << 30));
  sw->callback([sa] {
    sweep::MpiSession mpi;
    const bool root = mpi.rank() == 0;
    std::shared_ptr<const sweep::Sweep> s;
    sweep::RunOptions opt;
    try {
      sweep::FormatOf(sa->output);
      s = sweep::Sweep::Load(sa->file);
      sweep::Selection& sel = opt.selection;
      sel.to = s->size();
      if (!sa->shard.empty()) {
        const std::size_t slash = sa->shard.find('/');
        if (slash == std::string::npos)
          throw CLI::ValidationError("--shard", "expected i/N, e.g. 0/4");
        sel.shard_index = ParseCount("--shard", sa->shard.substr(0, slash));
        sel.shard_count = ParseCount("--shard", sa->shard.substr(slash + 1));
        if (sel.shard_count < 1 || sel.shard_index >= sel.shard_count) {
          throw CLI::ValidationError("--shard",
                                     fmt::format("expected 0 <= i < N, got {}", sa->shard));
        }
      }
      if (!sa->points.empty()) {
        const std::size_t colon = sa->points.find(':');
        if (colon == std::string::npos)
          throw CLI::ValidationError("--points", "expected FROM:TO, e.g. 0:1000");
        const std::string a = sa->points.substr(0, colon), b = sa->points.substr(colon + 1);
        sel.from = a.empty() ? 0 : ParseCount("--points", a);
        sel.to = b.empty() ? s->size() : ParseCount("--points", b);
        if (sel.to > s->size()) {
          throw CLI::ValidationError(
              "--points", fmt::format("TO {} is beyond the sweep's {} points", sel.to, s->size()));
        }
        if (sel.from >= sel.to) {
          throw CLI::ValidationError(
              "--points", fmt::format("empty range {}: FROM must be below TO", sa->points));
        }
      }
      const std::uint64_t n = sel.Count();
      if (n == 0) throw CLI::ValidationError("--shard", "the selection holds no point");
      if (n > sa->max_points && !sa->yes) {
        throw CLI::ValidationError(
            "sweep", fmt::format("{} selects {} points, more than the limit of {}; pass --yes to "
                                 "run them (or raise --max-points)",
                                 sa->file, n, sa->max_points));
      }
    } catch (...) {
      if (root) throw;
      throw CLI::RuntimeError(2);  // every rank finds the same error; rank 0 reports it
    }
    // Rank 0 opens the results and tells the others what is already done.
    std::unique_ptr<sweep::ResultSink> sink;
    bool ok = true;
    std::string error;
    if (root) {
      try {
        sink =
            sweep::OpenResults(sa->output, {s->id(), s->name(), s->text()}, sa->resume, &opt.done);
        if (!sa->resume) {
          const std::uint64_t clash =
              std::count_if(opt.done.begin(), opt.done.end(),
                            [&](std::uint64_t p) { return opt.selection.Contains(p); });
          if (clash > 0) {
            throw std::runtime_error(fmt::format(
                "{} already holds {} of the selected points of sweep {}; pass --resume to "
                "complete the sweep",
                sa->output, clash, s->id()));
          }
        }
      } catch (const std::exception& e) {
        ok = false;
        error = e.what();
      }
    }
    if (!mpi.ShareStart(ok, &opt.done)) {
      if (root) throw std::runtime_error(error);
      throw CLI::RuntimeError(2);
    }
    opt.jobs = sa->jobs > 0 ? sa->jobs : DefaultJobs();
    opt.progress = !sa->quiet;
    opt.commit_rows = sa->commit_every;
    opt.label = "sweep " + s->name();
    const std::uint64_t already =
        opt.selection.Count() - sweep::RemainingPoints(opt.selection, opt.done);
    if (root && !sa->quiet) {
      fmt::print(stderr,
                 "robosched: sweep {}: {} points in the sweep, {} selected, {} already in {}; {} "
                 "process(es) x {} thread(s)\n",
                 s->id(), s->size(), opt.selection.Count(), already, sa->output, mpi.size(),
                 opt.jobs);
    }
    try {
      sweep::RunSweep(*s, opt, sink.get(), mpi);
      sink.reset();
    } catch (const std::exception& e) {
      fmt::print(stderr, "robosched: error: {}\n", e.what());
      if (mpi.size() > 1) mpi.Abort(2);
      throw CLI::RuntimeError(2);
    }
  });

  // ---- merge --------------------------------------------------------------------------------
  auto* mg = app.add_subcommand(
      "merge",
      "Join the outputs of sweep shards (--shard i/N) into one results file, in point "
      "order: for CSV the same bytes as one run of the whole sweep.");
  struct MergeArgs {
    std::vector<std::string> inputs;
    std::string output;
  };
  auto ma = std::make_shared<MergeArgs>();
  mg->add_option("inputs", ma->inputs, "Shard results (all .csv or all .sqlite)")
      ->required()
      ->check(CLI::ExistingFile);
  mg->add_option("-o,--output", ma->output, "Merged results (.csv or .sqlite)")->required();
  mg->callback([ma] {
    const std::uint64_t rows = sweep::MergeResults(ma->inputs, ma->output);
    fmt::print(stderr, "robosched: merged {} rows from {} files into {}\n", rows, ma->inputs.size(),
               ma->output);
  });

  // ---- summarize ----------------------------------------------------------------------------
  auto* su =
      app.add_subcommand("summarize",
                         "Mean, standard deviation and 95 % interval of the mean of sweep metrics, "
                         "grouped by parameters (over the seeds and every other axis).");
  struct SummaryArgs {
    std::string results, by, metrics, sweep, format = "text";
  };
  auto ua = std::make_shared<SummaryArgs>();
  su->add_option("results", ua->results, "Results (.csv or .sqlite)")
      ->required()
      ->check(CLI::ExistingFile);
  su->add_option("--by", ua->by,
                 "Grouping columns, comma-separated, e.g. scheduler,quantum (default: none)");
  su->add_option("--metrics", ua->metrics,
                 "Metrics, comma-separated (default total_s,mean_flow_s,mean_wait_s,"
                 "context_switches)");
  su->add_option("--sweep", ua->sweep, "SQLite: only this sweep id (NAME-HASH)");
  su->add_option("--format", ua->format, "Output: text or csv")
      ->check(CLI::IsMember({"text", "csv"}));
  su->callback([ua] {
    sweep::SummaryOptions o;
    o.by = SplitList(ua->by);
    o.metrics = SplitList(ua->metrics);
    o.sweep = ua->sweep;
    o.format = ua->format;
    fmt::print("{}", sweep::Summarize(ua->results, o));
  });
}

}  // namespace robosched::cli
