#include "robosched/behaviors/learning/demo_generator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "robosched/common/random.hpp"

namespace robosched::learning {

Pose DefaultHomePose() { return Pose::FromWxyz({0.40, 0.0, 0.40}, 0.0, 1.0, 0.0, 0.0); }

namespace {

constexpr double kPi = std::numbers::pi;

double MinJerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}

double Yaw(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

/// A phase of the plan: duration and the pose / gripper at normalised time tau in [0, 1].
struct Phase {
  double duration_s;
  std::function<Pose(double)> pose;
  double gripper_before;
  double gripper_after;
  double switch_tau;  ///< Gripper jumps from before to after at this tau.
};

Pose Blend(const Eigen::Vector3d& p, const Eigen::Quaterniond& a, const Eigen::Quaterniond& b,
           double s) {
  Pose out;
  out.position = p;
  out.orientation = a.slerp(s, b).normalized();
  return out;
}

}  // namespace

Trajectory GenerateDemo(const DemoTask& task, const DemoParams& prm, std::uint64_t seed) {
  const SceneObject* obj = task.scene.Find(task.object_id);
  const SceneObject* bin = task.scene.Find(task.bin_id);
  if (!obj || !bin) {
    throw std::invalid_argument(
        fmt::format("demo task '{}': object '{}' or bin '{}' not in its scene", task.name,
                    task.object_id, task.bin_id));
  }
  Random rng(seed);
  auto vary = [&](double v) { return v * rng.Uniform(0.9, 1.1); };  // human variability
  const Pose home = task.scene.tcp_start;
  const Eigen::Quaterniond down = DefaultHomePose().orientation;
  const Eigen::Quaterniond q_grasp = YawRotation(Yaw(obj->resource.pose.orientation)) * down;
  const Eigen::Quaterniond q_place = YawRotation(Yaw(bin->resource.pose.orientation)) * down;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d grasp = obj->resource.pose.position;
  const Eigen::Vector3d pregrasp = grasp + prm.pregrasp_height_m * up;
  const Eigen::Vector3d lift = grasp + prm.lift_height_m * up;
  const Eigen::Vector3d preplace = bin->resource.pose.position + prm.preplace_height_m * up;
  const Eigen::Vector3d place =
      bin->resource.pose.position +
      (0.5 * bin->resource.size_m.z() + 0.5 * obj->resource.size_m.z() + prm.place_clearance_m) *
          up;
  auto travel = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double min_s) {
    return std::max(min_s, vary((b - a).norm() / prm.mean_speed_m_s));
  };

  std::vector<Phase> plan;
  auto still = [&](const Pose& p, double dur, double g0, double g1, double sw) {
    plan.push_back({dur, [p](double) { return p; }, g0, g1, sw});
  };
  auto line = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Quaterniond& qa,
                  const Eigen::Quaterniond& qb, double dur, double g, double bow) {
    // A minimum-jerk line with an optional sideways bow (horizontal, perpendicular to a -> b).
    Eigen::Vector3d side = up.cross(b - a);
    side = side.norm() > 1e-9 ? Eigen::Vector3d(side.normalized()) : Eigen::Vector3d::UnitY();
    plan.push_back({dur,
                    [=](double tau) {
                      const double s = MinJerk(tau);
                      return Blend(a + s * (b - a) + bow * std::sin(kPi * s) * side, qa, qb, s);
                    },
                    g, g, 2.0});
  };

  // 1. rest at home, 2. reach to above the object, 3. approach, 4. grasp, 5. lift.
  still(home, vary(prm.dwell_s), 0.0, 0.0, 2.0);
  const double bow = prm.reach_curvature_m * rng.Uniform(-1.0, 1.0);
  line(home.position, pregrasp, home.orientation, q_grasp, travel(home.position, pregrasp, 1.2),
       0.0, bow);
  line(pregrasp, grasp, q_grasp, q_grasp, vary(1.0), 0.0, 0.0);
  still(Blend(grasp, q_grasp, q_grasp, 0.0), vary(prm.grasp_dwell_s), 0.0, 1.0, 0.45);
  line(grasp, lift, q_grasp, q_grasp, vary(0.9), 1.0, 0.0);
  // 6. transfer to above the bin.
  {
    const Eigen::Vector3d a = lift, b = preplace;
    const Eigen::Vector3d dir = (b - a).normalized();
    Eigen::Vector3d e1 = up - up.dot(dir) * dir;
    e1 = e1.norm() > 1e-9 ? Eigen::Vector3d(e1.normalized()) : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d e2 = dir.cross(e1);
    const TransferShape shape = task.shape;
    const double arch = vary(prm.arch_height_m), radius = vary(prm.spiral_radius_m);
    const double turns = prm.spiral_turns;
    const double extra = shape == TransferShape::kSpiral ? 1.6 : 1.0;
    plan.push_back({travel(a, b, 1.5) * extra,
                    [=](double tau) {
                      const double s = MinJerk(tau);
                      Eigen::Vector3d p = a + s * (b - a);
                      const double env = std::sin(kPi * s);
                      if (shape == TransferShape::kArched) p += arch * env * up;
                      if (shape == TransferShape::kSpiral) {
                        const double ang = 2.0 * kPi * turns * s;
                        p += radius * env * (std::sin(ang) * e1 + (1.0 - std::cos(ang)) * 0.5 * e2);
                        p += 0.5 * radius * env * up;
                      }
                      return Blend(p, q_grasp, q_place, s);
                    },
                    1.0, 1.0, 2.0});
  }
  // 7. place, 8. release, 9. retreat, 10. return home, 11. rest.
  line(preplace, place, q_place, q_place, vary(0.9), 1.0, 0.0);
  still(Blend(place, q_place, q_place, 0.0), vary(prm.release_dwell_s), 1.0, 0.0, 0.4);
  line(place, preplace, q_place, q_place, vary(0.8), 0.0, 0.0);
  if (prm.return_home) {
    line(preplace, home.position, q_place, home.orientation, travel(preplace, home.position, 1.2),
         0.0, prm.reach_curvature_m * rng.Uniform(-1.0, 1.0));
    still(home, vary(prm.dwell_s), 0.0, 0.0, 2.0);
  } else {
    // Detach: straight up from the bin, then rest there.
    const Eigen::Vector3d detach = bin->resource.pose.position + prm.detach_height_m * up;
    line(preplace, detach, q_place, q_place, travel(preplace, detach, 0.6), 0.0, 0.0);
    still(Blend(detach, q_place, q_place, 0.0), vary(prm.dwell_s), 0.0, 0.0, 2.0);
  }

  double total = 0.0;
  for (const auto& ph : plan) total += ph.duration_s;

  // Tremor: two sinusoids per axis in the 8-12 Hz band with random phases, plus white noise.
  std::array<double, 6> f{}, phi{};
  for (std::size_t i = 0; i < 6; ++i) {
    f[i] = rng.Uniform(8.0, 12.0);
    phi[i] = rng.Uniform(0.0, 2.0 * kPi);
  }
  std::array<double, 3> rf{}, rphi{};
  for (std::size_t i = 0; i < 3; ++i) {
    rf[i] = rng.Uniform(6.0, 10.0);
    rphi[i] = rng.Uniform(0.0, 2.0 * kPi);
  }

  Trajectory out;
  double t = 0.0;
  std::size_t phase = 0;
  double phase_start = 0.0;
  while (true) {
    while (phase + 1 < plan.size() && t > phase_start + plan[phase].duration_s) {
      phase_start += plan[phase].duration_s;
      ++phase;
    }
    const Phase& ph = plan[phase];
    const double tau = std::clamp((t - phase_start) / ph.duration_s, 0.0, 1.0);
    TrajectorySample s;
    s.t_s = t;
    s.pose = ph.pose(tau);
    s.gripper = tau < ph.switch_tau ? ph.gripper_before : ph.gripper_after;
    Eigen::Vector3d tremor;
    for (int a = 0; a < 3; ++a) {
      const auto i = static_cast<std::size_t>(2 * a);
      tremor[a] = prm.tremor_amplitude_m * (0.6 * std::sin(2.0 * kPi * f[i] * t + phi[i]) +
                                            0.4 * std::sin(2.0 * kPi * f[i + 1] * t + phi[i + 1])) +
                  prm.sensor_noise_m * rng.Normal();
    }
    s.pose.position += tremor;
    Eigen::Vector3d rot;
    for (int a = 0; a < 3; ++a) {
      const auto i = static_cast<std::size_t>(a);
      rot[a] = prm.tremor_rotation_rad * std::sin(2.0 * kPi * rf[i] * t + rphi[i]);
    }
    s.pose.orientation = (Eigen::Quaterniond(Eigen::AngleAxisd(
                              rot.norm(), rot.norm() > 0 ? Eigen::Vector3d(rot.normalized())
                                                         : Eigen::Vector3d::UnitZ())) *
                          s.pose.orientation)
                             .normalized();
    out.samples.push_back(s);
    if (t >= total) break;
    double dt = prm.sample_period_s * (1.0 + prm.period_jitter * rng.Uniform(-1.0, 1.0));
    if (rng.Uniform01() < prm.dropout_probability) dt += prm.sample_period_s;
    t = std::min(total, t + dt);
  }
  return out;
}

namespace {

SceneObject MakeObject(const std::string& id, const std::string& type, const Eigen::Vector3d& size,
                       const Eigen::Vector3d& position, double yaw_deg, const std::string& color) {
  SceneObject o;
  o.resource.id = id;
  o.resource.type = type;
  o.resource.kind = ResourceKind::kSceneObject;
  o.resource.size_m = size;
  o.resource.pose.position = position;
  o.resource.pose.orientation = YawRotation(yaw_deg * kPi / 180.0);
  o.resource.features["color"] = color;
  o.hull_radius_m = DefaultHullRadius(size);
  return o;
}

}  // namespace

std::vector<DemoTask> DefaultDemoTasks() {
  const Eigen::Vector3d bin_size(0.20, 0.20, 0.08);
  std::vector<DemoTask> tasks;
  auto task = [&](const std::string& name, SceneObject object, SceneObject bin,
                  TransferShape shape) {
    DemoTask t;
    t.name = name;
    t.scene.tcp_start = DefaultHomePose();
    t.object_id = object.resource.id;
    t.bin_id = bin.resource.id;
    t.scene.objects = {std::move(object), std::move(bin)};
    t.shape = shape;
    tasks.push_back(std::move(t));
  };
  // Positions are object centres on the table (z = half height). The demonstration scenes are
  // the paper workcell (experiments/scenarios/paper_setting1.yaml): the bins on an arc around
  // the robot base (0.60-0.66 m), each object midway between the two objects of its behavior
  // there (0.50-0.56 m from the base, well within the robot's reach).
  task("pick_red",
       MakeObject("cube_red", "cube", {0.05, 0.05, 0.05}, {0.437, 0.254, 0.025}, 0.0, "red"),
       MakeObject("bin_red", "bin", bin_size, {0.155, 0.58, 0.04}, 0.0, "red"),
       TransferShape::kArched);
  task("pick_green",
       MakeObject("cylinder_green", "cylinder", {0.05, 0.05, 0.08}, {0.399, 0.387, 0.04}, 0.0,
                  "green"),
       MakeObject("bin_green", "bin", bin_size, {0.65, 0.115, 0.04}, 0.0, "green"),
       TransferShape::kStraight);
  task("pick_blue",
       MakeObject("box_blue", "box", {0.08, 0.05, 0.04}, {0.382, -0.368, 0.02}, 30.0, "blue"),
       MakeObject("bin_blue", "bin", bin_size, {0.155, -0.58, 0.04}, 0.0, "blue"),
       TransferShape::kSpiral);
  return tasks;
}

std::vector<std::string> WriteDefaultDemos(const std::string& dir, std::uint64_t seed,
                                           const DemoParams& params) {
  std::vector<std::string> names;
  const auto tasks = DefaultDemoTasks();
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const auto& t = tasks[i];
    const std::filesystem::path folder = std::filesystem::path(dir) / t.name;
    std::filesystem::create_directories(folder);
    const Trajectory demo = GenerateDemo(t, params, seed + i);
    SaveTrajectoryCsv(demo, (folder / "demo.csv").string());
    const std::string header = fmt::format(
        "# Demonstration scene of '{}' (generated by `robosched demo-generate`, seed {}).\n"
        "# Metres, quaternions (w, x, y, z); object poses are bounding-box centres.\n",
        t.name, seed + i);
    WriteTextFile((folder / "scene.yaml").string(), header + FormatScene(t.scene));
    names.push_back(t.name);
  }
  return names;
}

}  // namespace robosched::learning
