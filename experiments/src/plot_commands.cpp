// plot gantt, plot sweep: the matplotlib scripts in experiments/ on the command line.
#include <fmt/format.h>

#include <string>
#include <vector>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "plot_script.hpp"

namespace robosched::cli {

void RegisterPlotCommands(CLI::App& app) {
  auto* plot = app.add_subcommand(
      "plot", "Draw a PNG from a run's trace or a sweep's results (needs python3-matplotlib).");
  plot->require_subcommand(1);

  // ---- plot gantt ---------------------------------------------------------------------------
  struct GanttArgs {
    std::string trace, out, title = "robosched schedule", data;
  };
  auto ga = std::make_shared<GanttArgs>();
  auto* gantt = plot->add_subcommand(
      "gantt",
      "Gantt chart of a `run --trace` CSV: one row per process, task motion in its behavior's "
      "colour, ready time light, deploy/regrasp/restore/connect work on the row of the process "
      "whose object moves, creation, failure and unstable-placement marks.");
  AddInputFile(*gantt, "trace", ga->trace, "Trace CSV (robosched run --trace)");
  gantt->add_option("-o,--output", ga->out, "PNG to write")->required();
  gantt->add_option("--title", ga->title, "Title")->capture_default_str();
  gantt->add_option("--data", ga->data,
                    "Also write the drawn bars and marks as CSV (kind,process,start_s,end_s)");
  gantt->callback([ga] {
    std::vector<std::string> args{ga->trace, ga->out, ga->title};
    if (!ga->data.empty()) args.insert(args.end(), {"--data", ga->data});
    RunPlotScript("gantt.py", args, ga->out);
    fmt::print("wrote {}\n", ga->out);
  });

  // ---- plot sweep ---------------------------------------------------------------------------
  struct SweepArgs {
    std::string results, out, x = "quantum_s", y = "total_s", by = "scheduler", title, data;
    std::vector<std::string> where;
  };
  auto sa = std::make_shared<SweepArgs>();
  auto* sweep = plot->add_subcommand(
      "sweep",
      "Mean of --y against --x, one line per value of --by, with 95 % interval bands, over the "
      "completed rows of sweep results (CSV or SQLite).");
  AddInputFile(*sweep, "results", sa->results, "Sweep results (RESULTS.csv or RESULTS.sqlite)");
  sweep->add_option("-o,--output", sa->out, "PNG to write")->required();
  sweep->add_option("--x", sa->x, "Column on the x axis")->capture_default_str();
  sweep->add_option("--y", sa->y, "Metric column on the y axis")->capture_default_str();
  sweep->add_option("--by", sa->by, "Column whose values are the lines")->capture_default_str();
  sweep->add_option("--where", sa->where, "Only rows with COL=VALUE (repeatable)");
  sweep->add_option("--title", sa->title, "Title");
  sweep->add_option("--data", sa->data,
                    "Also write the plotted points as CSV (group,x,mean,half,n)");
  sweep->callback([sa] {
    std::vector<std::string> args{"lines", sa->results, sa->out, "--x", sa->x,
                                  "--y",   sa->y,       "--by",  sa->by};
    for (const auto& w : sa->where) args.insert(args.end(), {"--where", w});
    if (!sa->title.empty()) args.insert(args.end(), {"--title", sa->title});
    if (!sa->data.empty()) args.insert(args.end(), {"--data", sa->data});
    RunPlotScript("plot_sweep.py", args, sa->out);
    fmt::print("wrote {}\n", sa->out);
  });
}

}  // namespace robosched::cli
