// learn, generalize, demo-generate: single-shot learning from one demonstration (docs/learning.md).
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_shared.hpp"
#include "commands.hpp"
#include "plot_script.hpp"
#include "robosched/behaviors/behavior_io.hpp"
#include "robosched/behaviors/learning/demo_generator.hpp"
#include "robosched/behaviors/learning/demo_import.hpp"
#include "robosched/behaviors/learning/demonstration_io.hpp"
#include "robosched/behaviors/learning/generalization.hpp"
#include "robosched/behaviors/learning/learner.hpp"
#include "robosched/common/csv_writer.hpp"

namespace robosched::cli {
namespace {

namespace fs = std::filesystem;
using namespace robosched::learning;

constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Runs experiments/plot_segments.py; throws with a clear message when the plot cannot be made.
void RunPlot(const std::vector<std::string>& args, const std::string& png) {
  RunPlotScript("plot_segments.py", args, png);
  fmt::print("wrote plot {}\n", png);
}

std::string ObjectsCsv(const Scene& scene) {
  CsvWriter csv;
  csv.Row({"id", "type", "x", "y", "z", "hull_radius_m"});
  const auto& arm = scene.tcp_start.position;
  csv.Field("arm").Field("arm").Field(arm.x()).Field(arm.y()).Field(arm.z());
  csv.Field(scene.tcp_hull_radius_m).EndRow();
  for (const auto& o : scene.objects) {
    const auto& p = o.resource.pose.position;
    csv.Field(o.resource.id).Field(o.resource.type).Field(p.x()).Field(p.y()).Field(p.z());
    csv.Field(o.hull_radius_m).EndRow();
  }
  return csv.Take();
}

std::string Stem(const std::string& png) {
  fs::path p(png);
  return (p.parent_path() / p.stem()).string();
}

/// "paper" / "progress" for --transfer.
TransferRepresentation ParseTransfer(const std::string& v) {
  if (v == "paper") return TransferRepresentation::kPaper;
  if (v == "progress") return TransferRepresentation::kProgress;
  throw std::invalid_argument(fmt::format("--transfer: expected paper or progress, got '{}'", v));
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) fmt::print(stderr, "warning: {}\n", w);
}

struct LearnArgs {
  std::string demo, scene, out, name, plot, transfer = "progress", report;
};

void RunLearn(const LearnArgs& a) {
  const Trajectory demo = LoadTrajectoryCsv(a.demo);
  const Scene scene = LoadScene(a.scene);
  LearnOptions opt;
  opt.name = a.name.empty() ? fs::path(a.out).stem().string() : a.name;
  opt.transfer = ParseTransfer(a.transfer);
  const LearnedDemonstration learned = Learn(demo, scene, opt);
  PrintWarnings(learned.warnings);
  fmt::print("behavior '{}': {} samples, {} frames (", opt.name, demo.size(),
             learned.frames.size());
  for (std::size_t i = 0; i < learned.frames.size(); ++i) {
    fmt::print("{}f{}={}", i ? ", " : "", i, learned.frames[i].ref);
  }
  fmt::print("), {} segments\n", learned.segmentation.segments.size());
  fmt::print("{}", DescribeSegments(learned, demo));
  // The quality numbers of the demonstration itself (reproduced in its own scene).
  const FramePoses demo_poses = MatchScene(learned.behavior, scene, &scene).poses;
  const QualityReport quality = AssessReproduction(learned.behavior, demo_poses, demo_poses);
  fmt::print("{}", DescribeQuality(quality));
  if (!a.report.empty()) {
    WriteTextFile(a.report, QualityReportJson(quality));
    fmt::print("wrote report {}\n", a.report);
  }
  const std::string text = SaveBehavior(learned.behavior);
  WriteTextFile(a.out, text);
  fmt::print("wrote behavior {}\n", a.out);
  if (!a.plot.empty()) {
    CsvWriter csv;
    csv.Row({"t", "x", "y", "z", "gripper", "segment", "kind", "frame"});
    for (std::size_t k = 0; k < learned.segmentation.segments.size(); ++k) {
      const Segment& s = learned.segmentation.segments[k];
      const bool obj = s.kind == Segment::Kind::kObject;
      const std::string frame =
          obj ? learned.frames[static_cast<std::size_t>(s.frame)].ref
              : fmt::format("{}->{}", learned.frames[static_cast<std::size_t>(s.frame)].ref,
                            learned.frames[static_cast<std::size_t>(s.to_frame)].ref);
      for (std::size_t j = s.begin; j < s.end; ++j) {
        const auto& smp = demo.samples[j];
        const auto& p = smp.pose.position;
        csv.Field(smp.t_s).Field(p.x()).Field(p.y()).Field(p.z()).Field(smp.gripper).Field(k);
        csv.Field(obj ? "object" : "transfer").Field(frame).EndRow();
      }
    }
    const std::string stem = Stem(a.plot);
    WriteTextFile(stem + "_samples.csv", csv.text());
    WriteTextFile(stem + "_objects.csv", ObjectsCsv(scene));
    RunPlot({"segments", stem + "_samples.csv", stem + "_objects.csv", a.plot}, a.plot);
  }
}

struct GeneralizeArgs {
  std::string behavior, scene, out, demo_scene, plot, transfer, report;
  std::vector<std::string> shifts;
  std::string transform;
  double blend_window_s = GeneralizeOptions{}.blend_window_s;
};

void RunGeneralize(const GeneralizeArgs& a) {
  const Behavior loaded = LoadBehavior(a.behavior);
  const Scene original = LoadScene(a.scene);
  Scene scene = original;
  for (const auto& s : a.shifts) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument(fmt::format("--shift '{}': expected ID=dx,dy,dz,dyaw_deg", s));
    }
    const std::string id = s.substr(0, eq);
    const auto v = ParseNumbers(s.substr(eq + 1), 4, fmt::format("--shift {}", id));
    scene = ShiftObject(scene, id, {v[0], v[1], v[2]}, v[3] * kDegToRad);
  }
  if (!a.transform.empty()) {
    const auto v = ParseNumbers(a.transform, 4, "--transform-scene");
    scene = TransformScene(scene, {v[0], v[1], v[2]}, v[3] * kDegToRad);
  }
  std::unique_ptr<Scene> demo_scene;
  if (!a.demo_scene.empty()) demo_scene = std::make_unique<Scene>(LoadScene(a.demo_scene));
  GeneralizeOptions opt;
  opt.blend_window_s = a.blend_window_s;
  // The demonstration's scene (the original --scene unless --demo-scene): where a transfer is
  // converted to the other representation, and what the report compares with.
  const Scene& demo_ref = demo_scene ? *demo_scene : original;
  const FramePoses demo_poses = MatchScene(loaded, demo_ref, &demo_ref).poses;
  const Behavior behavior =
      a.transfer.empty() ? loaded : ConvertTransfers(loaded, demo_poses, ParseTransfer(a.transfer));
  const SceneMatch match = MatchScene(behavior, scene, demo_scene ? demo_scene.get() : &original);
  for (const auto& [ref, id] : match.object_of) fmt::print("matched {} -> {}\n", ref, id);
  const Trajectory repro = Reproduce(behavior, match.poses, opt);
  SaveTrajectoryCsv(repro, a.out);
  fmt::print("wrote {} samples ({:.2f} s, path {:.3f} m) to {}\n", repro.size(), repro.Duration(),
             repro.PathLength(), a.out);
  const QualityReport quality = AssessReproduction(behavior, match.poses, demo_poses, opt);
  fmt::print("{}", DescribeQuality(quality));
  if (!a.report.empty()) {
    WriteTextFile(a.report, QualityReportJson(quality));
    fmt::print("wrote report {}\n", a.report);
  }
  if (!a.plot.empty()) {
    const Trajectory before = Reproduce(behavior, demo_poses, opt);
    const std::string stem = Stem(a.plot);
    SaveTrajectoryCsv(before, stem + "_original.csv");
    WriteTextFile(stem + "_original_objects.csv", ObjectsCsv(demo_ref));
    WriteTextFile(stem + "_objects.csv", ObjectsCsv(scene));
    // The other transfer representation in the same scene, for comparison.
    bool has_transfer = false;
    TransferRepresentation used = TransferRepresentation::kPaper;
    for (const auto& t : behavior.transitions()) {
      if (!t.action.IsAbstract() && t.action.frame.kind == FrameSpec::Kind::kTransfer) {
        has_transfer = true;
        used = t.action.frame.transfer;
      }
    }
    std::vector<std::string> args = {"repro",
                                     stem + "_original.csv",
                                     a.out,
                                     stem + "_original_objects.csv",
                                     stem + "_objects.csv",
                                     a.plot};
    if (has_transfer) {
      const TransferRepresentation other = used == TransferRepresentation::kPaper
                                               ? TransferRepresentation::kProgress
                                               : TransferRepresentation::kPaper;
      const Trajectory alt =
          Reproduce(ConvertTransfers(behavior, demo_poses, other), match.poses, opt);
      SaveTrajectoryCsv(alt, stem + "_other.csv");
      args.insert(args.end(), {stem + "_other.csv", fmt::format("transfer: {}", ToString(used)),
                               fmt::format("transfer: {}", ToString(other))});
    }
    RunPlot(args, a.plot);
  }
}

struct ImportArgs {
  std::string format, file, out, order, interpolation = "minimum-jerk", time_column = "time";
  double rate_hz = 100.0;
  double time_scale_s = 1.0;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void RunImport(const ImportArgs& a) {
  const QuaternionOrder order = a.order == "xyzw" ? QuaternionOrder::kXyzw : QuaternionOrder::kWxyz;
  const std::string text = ReadAll(a.file);
  Trajectory t;
  if (a.format == "ros-csv") {
    t = ParseRosPoseCsv(text, a.file, order, a.time_column, a.time_scale_s);
  } else {
    t = ParseKeyframeCsv(text, a.file, order,
                         a.interpolation == "linear" ? KeyframeInterpolation::kLinear
                                                     : KeyframeInterpolation::kMinimumJerk,
                         a.rate_hz);
  }
  // Through the project's own parser: what is written is what `learn` reads.
  const std::string csv = FormatTrajectoryCsv(t);
  ParseTrajectoryCsv(csv, a.out);
  WriteTextFile(a.out, csv);
  fmt::print("wrote {} samples ({:.2f} s, path {:.3f} m) to {}\n", t.size(), t.Duration(),
             t.PathLength(), a.out);
}

}  // namespace

void RegisterLearningCommands(CLI::App& app) {
  {
    auto args = std::make_shared<ImportArgs>();
    CLI::App* cmd = app.add_subcommand(
        "import-demo",
        "Convert a recorded demonstration to the demonstration CSV that `learn` reads "
        "(t,x,y,z,qw,qx,qy,qz,gripper). FORMAT ros-csv: a pose CSV with a header, a time column, "
        "x,y,z (m) and the four quaternion columns right after z, optional gripper column (0..1). "
        "FORMAT keyframes: header t,x,y,z,q1,q2,q3,q4,gripper, one keyframe per row, sampled at "
        "--rate with linear or minimum-jerk interpolation. The quaternion order is never "
        "guessed: --quaternion-order is required.");
    cmd->add_option("FORMAT", args->format, "ros-csv or keyframes")
        ->required()
        ->check(CLI::IsMember({"ros-csv", "keyframes"}));
    cmd->add_option("FILE", args->file, "The recorded file")->required()->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", args->out, "Demonstration CSV to write")->required();
    cmd->add_option("--quaternion-order", args->order,
                    "Order of the four quaternion columns in FILE: xyzw (ROS) or wxyz")
        ->required()
        ->check(CLI::IsMember({"xyzw", "wxyz"}));
    cmd->add_option("--time-column", args->time_column, "ros-csv: name of the time column")
        ->capture_default_str();
    cmd->add_option("--time-scale", args->time_scale_s,
                    "ros-csv: seconds per unit of the time column (1e-9 for nanosecond stamps)")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--interpolation", args->interpolation,
                    "keyframes: linear or minimum-jerk (rest to rest at every keyframe)")
        ->capture_default_str()
        ->check(CLI::IsMember({"linear", "minimum-jerk"}));
    cmd->add_option("--rate", args->rate_hz, "keyframes: sample rate, Hz")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->callback([args] { RunImport(*args); });
  }
  {
    auto args = std::make_shared<LearnArgs>();
    CLI::App* cmd = app.add_subcommand(
        "learn",
        "Learn a behavior from one demonstration (paper Sec. 3): segment the trajectory into "
        "object-frame and transfer segments, express each in its frame and write a behavior YAML. "
        "Prints the segments (sample ranges, frames, objects).");
    cmd->add_option("DEMO", args->demo,
                    "Demonstration CSV, header t,x,y,z,qw,qx,qy,qz,gripper: time in s (strictly "
                    "increasing), TCP position in m (world), unit quaternion (w,x,y,z), gripper 0 "
                    "open / 1 closed")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--scene", args->scene,
                    "Scene YAML of the demonstration: tcp_start pose and objects (poses in m, "
                    "quaternions w,x,y,z; optional hull_radius_m per object, m)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", args->out, "Behavior YAML to write")->required();
    cmd->add_option(
        "--name", args->name,
        "Behavior name (also the key of its applied counts); default: the output file's "
        "stem");
    cmd->add_option("--plot", args->plot,
                    "Also plot the samples coloured by frame (PNG; needs /usr/bin/python3 with "
                    "matplotlib; the fed CSVs are written next to it)");
    cmd->add_option("--transfer", args->transfer,
                    "Transfer representation: progress (arc-length progress between the "
                    "demonstrated exit and entry points, offsets in m) or paper (the paper's "
                    "stretched transfer frame)")
        ->capture_default_str()
        ->check(CLI::IsMember({"paper", "progress"}));
    cmd->add_option("--report", args->report,
                    "Also write the per-segment quality numbers of the demonstration (JSON: "
                    "length m, duration s, peak speed m/s, rad/s, acceleration m/s^2, ...)");
    cmd->callback([args] { RunLearn(*args); });
  }
  {
    auto args = std::make_shared<GeneralizeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "generalize",
        "Reproduce a learned behavior in a scene (paper Sec. 3.2): match its objects by type and "
        "features, rebuild object and transfer frames, map the segments to world and blend them. "
        "Writes the trajectory CSV (t,x,y,z,qw,qx,qy,qz,gripper; s, m).");
    cmd->add_option("BEHAVIOR", args->behavior, "Behavior YAML (from `robosched learn`)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--scene", args->scene, "Scene YAML to reproduce in (same schema as learn's)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", args->out, "Trajectory CSV to write")->required();
    cmd->add_option("--shift", args->shifts,
                    "Move one object before reproducing: ID=dx,dy,dz,dyaw_deg (m, m, m, degrees); "
                    "p -> p + d, q -> Rz(dyaw) q. Repeatable; applied before --transform-scene")
        ->take_all();
    cmd->add_option(
        "--transform-scene", args->transform,
        "Rigid motion of the whole scene incl. tcp_start: dx,dy,dz,yaw_deg (m, degrees); "
        "p -> Rz(yaw) p + d, q -> Rz(yaw) q");
    cmd->add_option(
           "--demo-scene", args->demo_scene,
           "Scene of the demonstration, for the tie-break between equally matching objects "
           "(nearest to the demo pose); default: --scene before shifts")
        ->check(CLI::ExistingFile);
    cmd->add_option("--blend-window", args->blend_window_s,
                    "Sigmoid blend window between segments, s (0 = no blending)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--plot", args->plot,
                    "Also plot the reproduction against the original scene's and against the "
                    "other transfer representation's, with the objects and the speeds (PNG; needs "
                    "/usr/bin/python3 with matplotlib)");
    cmd->add_option("--transfer", args->transfer,
                    "Re-express the behavior's transfer segments first: paper or progress "
                    "(converted in the demonstration scene: --demo-scene, else --scene before "
                    "shifts); default: as the behavior file says")
        ->check(CLI::IsMember({"paper", "progress"}));
    cmd->add_option("--report", args->report,
                    "Write the quality report (JSON): per segment its frame, length m, duration s, "
                    "peak speed m/s and rad/s, peak acceleration m/s^2, stretch factor, worst "
                    "deviation from the straight line between its end points m, and the "
                    "demonstration's; warnings");
    cmd->callback([args] { RunGeneralize(*args); });
  }
  {
    auto out = std::make_shared<std::string>();
    auto seed = std::make_shared<std::uint64_t>(kDefaultDemoSeed);
    CLI::App* cmd = app.add_subcommand(
        "demo-generate",
        "Regenerate the three shipped demonstrations (pick_red, pick_green, pick_blue): seeded, "
        "human-like kinesthetic pick-and-place demos at ~100 Hz with jitter and hand tremor. "
        "Writes DIR/<task>/demo.csv and DIR/<task>/scene.yaml (m, s).");
    cmd->add_option("--out", *out, "Output directory (e.g. experiments/demos)")->required();
    cmd->add_option("--seed", *seed, "Random seed (task i uses seed + i)")->capture_default_str();
    cmd->callback([out, seed] {
      for (const auto& name : WriteDefaultDemos(*out, *seed)) {
        fmt::print("wrote {}/{}/demo.csv and scene.yaml\n", *out, name);
      }
    });
  }
}

}  // namespace robosched::cli
