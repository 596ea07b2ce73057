#pragma once
/// @file engine_fixture.hpp
/// A kernel and workcell with a few objects and one deploy area, for the engine part tests.

#include <memory>

#include "robosched/sim/engine/workcell_state.hpp"
#include "support/resource_builders.hpp"

namespace robosched::testing {

/// Objects: "a" and "b" (4 cm cubes) and "bin" (a container); deploy area "deploy" with two
/// slots 10 cm apart, stacks of two, on a surface at z = 0.
struct EngineFixture {
  Scenario scenario;
  std::unique_ptr<Kernel> kernel;
  std::unique_ptr<engine::WorkcellState> world;
  ResourceIndex a = 0, b = 0, bin = 0;

  EngineFixture() {
    scenario.home = Pose{Eigen::Vector3d(0.3, 0.0, 0.4), Eigen::Quaterniond::Identity()};
    DeployArea area;
    area.id = "deploy";
    area.pose = Pose{Eigen::Vector3d(0.5, -0.3, 0.02), Eigen::Quaterniond::Identity()};
    area.slots = 2;
    area.stack = 2;
    area.pitch_m = 0.1;
    scenario.deploy_areas.push_back(area);
    kernel = std::make_unique<Kernel>(std::vector<BehaviorEntry>{},
                                      std::vector<Resource>{Robot("arm"), Robot("gripper")});
    world = std::make_unique<engine::WorkcellState>(scenario, *kernel);
    a = Add("a", "cube", Eigen::Vector3d(0.4, 0.1, 0.02));
    b = Add("b", "cube", Eigen::Vector3d(0.4, 0.2, 0.02));
    Resource box = Object("bin", "bin", "grey");
    box.size_m = Eigen::Vector3d(0.2, 0.2, 0.1);
    box.pose.position = Eigen::Vector3d(0.6, 0.3, 0.05);
    bin = kernel->AddResource(box);
    world->SetPlace(bin, engine::Place::kScene);
  }

  ResourceIndex Add(const std::string& id, const std::string& type, const Eigen::Vector3d& at) {
    Resource r = Object(id, type, "red");
    r.size_m = Eigen::Vector3d::Constant(0.04);
    r.pose.position = at;
    const ResourceIndex i = kernel->AddResource(r);
    world->SetPlace(i, engine::Place::kScene);
    return i;
  }
};

}  // namespace robosched::testing
