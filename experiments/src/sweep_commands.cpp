// sweep, merge, summarize: parameter sweeps over many episodes (docs/sweeps.md).
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <thread>
#include <tuple>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "robosched/sweep/results.hpp"
#include "robosched/sweep/runner.hpp"
#include "robosched/sweep/summary.hpp"
#include "robosched/sweep/sweep.hpp"

namespace robosched::cli {
namespace {

/// A point index or count: digits only, at most 18 of them.
std::optional<std::uint64_t> ParseCount(const std::string& s) {
  if (s.empty() || s.size() > 18 || s.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::stoull(s);
}

/// --shard i/N: 0 <= i < N.
std::optional<std::pair<std::uint64_t, std::uint64_t>> ParseShard(const std::string& s) {
  const std::size_t slash = s.find('/');
  if (slash == std::string::npos) return std::nullopt;
  const auto i = ParseCount(s.substr(0, slash)), n = ParseCount(s.substr(slash + 1));
  if (!i || !n || *i >= *n) return std::nullopt;
  return std::make_pair(*i, *n);
}

/// --points FROM:TO, either end omitted (nullopt); FROM < TO when both are given.
struct PointRange {
  std::optional<std::uint64_t> from, to;
};
std::optional<PointRange> ParsePoints(const std::string& s) {
  const std::size_t colon = s.find(':');
  if (colon == std::string::npos) return std::nullopt;
  const std::string a = s.substr(0, colon), b = s.substr(colon + 1);
  PointRange r;
  if (!a.empty() && !(r.from = ParseCount(a))) return std::nullopt;
  if (!b.empty() && !(r.to = ParseCount(b))) return std::nullopt;
  return r;
}

CLI::Validator ShardValidator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (ParseShard(s)) return "";
        return fmt::format("expected 0 <= i < N in i/N (e.g. 0/4), got '{}'", s.substr(0, 80));
      },
      "i/N");
}

CLI::Validator PointsValidator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto r = ParsePoints(s);
        if (!r) {
          return fmt::format("expected FROM:TO (point indices, e.g. 0:1000), got '{}'",
                             s.substr(0, 80));
        }
        if (r->from && r->to && *r->from >= *r->to)
          return fmt::format("empty range {}: FROM must be below TO", s);
        return "";
      },
      "FROM:TO");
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
    bool resume = false, force = false, yes = false;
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
  auto* resume = sw->add_flag("--resume", sa->resume,
                              "Keep the rows already in RESULTS and run only the missing points");
  sw->add_flag("--force", sa->force,
               "Overwrite existing results: a CSV file is started afresh, an SQLite database "
               "loses this sweep's selected points (without --resume or --force an existing "
               "RESULTS.csv, or selected points already in RESULTS.sqlite, are refused)")
      ->excludes(resume);
  sw->add_option("--shard", sa->shard,
                 "i/N: run only the points with index % N == i (job arrays; join with merge)")
      ->check(ShardValidator());
  sw->add_option("--points", sa->points,
                 "FROM:TO: run only points FROM <= index < TO (either end may be omitted)")
      ->check(PointsValidator());
  sw->add_flag("--yes,-y", sa->yes, "Run even if the sweep has more points than --max-points");
  sw->add_option("--max-points", sa->max_points,
                 "Refuse sweeps with more selected points than this without --yes (default "
                 "100000)");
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
      if (!sa->shard.empty()) std::tie(sel.shard_index, sel.shard_count) = *ParseShard(sa->shard);
      if (!sa->points.empty()) {
        const PointRange r = *ParsePoints(sa->points);
        sel.from = r.from.value_or(0);
        sel.to = r.to.value_or(s->size());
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
      throw CLI::RuntimeError(kExitBadInput);  // every rank finds the same error; rank 0 reports it
    }
    // Rank 0 opens the results and tells the others what is already done.
    std::unique_ptr<sweep::ResultSink> sink;
    bool ok = true;
    std::string error;
    if (root) {
      try {
        const sweep::OpenMode mode = sa->resume  ? sweep::OpenMode::kResume
                                     : sa->force ? sweep::OpenMode::kOverwrite
                                                 : sweep::OpenMode::kNew;
        const sweep::Selection& sel = opt.selection;
        sink = sweep::OpenResults(sa->output, sweep::IdentityOf(*s), mode, &opt.done,
                                  [&sel](std::uint64_t p) { return sel.Contains(p); });
      } catch (const std::exception& e) {
        ok = false;
        error = e.what();
      }
    }
    if (!mpi.ShareStart(ok, &opt.done)) {
      if (root) throw std::runtime_error(error);
      throw CLI::RuntimeError(kExitBadInput);
    }
    opt.jobs = sa->jobs > 0 ? sa->jobs : DefaultJobs();
    opt.progress = !Quiet();
    opt.commit_rows = sa->commit_every;
    opt.label = "sweep " + s->name();
    const std::uint64_t already =
        opt.selection.Count() - sweep::RemainingPoints(opt.selection, opt.done);
    if (root) {
      Note(fmt::format(
          "sweep {}: {} points in the sweep, {} selected, {} already in {}; {} process(es) x {} "
          "thread(s)",
          s->id(), s->size(), opt.selection.Count(), already, sa->output, mpi.size(), opt.jobs));
    }
    try {
      sweep::RunSweep(*s, opt, sink.get(), mpi);
      sink.reset();
    } catch (const std::exception& e) {
      fmt::print(stderr, "robosched: error: {}\n", e.what());
      if (mpi.size() > 1) mpi.Abort(kExitBadInput);
      throw CLI::RuntimeError(kExitBadInput);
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
    bool force = false;
  };
  auto ma = std::make_shared<MergeArgs>();
  mg->add_option("inputs", ma->inputs, "Shard results (all .csv or all .sqlite)")
      ->required()
      ->check(CLI::ExistingFile);
  mg->add_option("-o,--output", ma->output, "Merged results (.csv or .sqlite)")->required();
  mg->add_flag("--force", ma->force, "Overwrite the output if it exists (refused without)");
  mg->callback([ma] {
    const std::uint64_t rows = sweep::MergeResults(ma->inputs, ma->output, ma->force);
    Note(fmt::format("merged {} rows from {} files into {}", rows, ma->inputs.size(), ma->output));
  });

  // ---- summarize ----------------------------------------------------------------------------
  auto* su =
      app.add_subcommand("summarize",
                         "Mean, standard deviation and 95 % interval of the mean of sweep metrics, "
                         "grouped by parameters (over the seeds and every other axis).");
  struct SummaryArgs {
    std::string results, sweep, format = "text";
    std::vector<std::string> by, metrics;
  };
  auto ua = std::make_shared<SummaryArgs>();
  su->add_option("results", ua->results, "Results (.csv or .sqlite)")
      ->required()
      ->check(CLI::ExistingFile);
  su->add_option("--by", ua->by,
                 "Grouping columns, comma-separated, e.g. scheduler,quantum (default: none)")
      ->delimiter(',');
  su->add_option("--metrics", ua->metrics,
                 "Metrics, comma-separated (default total_s,mean_flow_s,mean_wait_s,"
                 "context_switches)")
      ->delimiter(',');
  su->add_option("--sweep", ua->sweep, "SQLite: only this sweep id (NAME-HASH)");
  su->add_option("--format", ua->format, "Output: text or csv")
      ->check(CLI::IsMember({"text", "csv"}));
  su->callback([ua] {
    sweep::SummaryOptions o;
    o.by = ua->by;
    o.metrics = ua->metrics;
    o.sweep = ua->sweep;
    o.format = ua->format;
    fmt::print("{}", sweep::Summarize(ua->results, o));
  });
}

}  // namespace robosched::cli
