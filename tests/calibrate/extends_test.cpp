// `extends:` in scenario files: the merge (maps key by key, lists and scalars replaced), paths
// resolving from the file that wrote them, errors naming the right file and line, cycles and
// depth refused.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>

#include "robosched/behaviors/yaml_error.hpp"
#include "robosched/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace robosched {
namespace {

const char* kBase =
    "name: base\n"
    "robot:\n"
    "  linear_speed_m_per_s: 0.2\n"
    "  grasp_s: 1.5\n"
    "jobs:\n"
    "  - {id: a, burst_s: 4}\n"
    "  - {id: b, burst_s: 6}\n"
    "scheduler: rr\n"
    "quantum_s: 2\n";

std::string ErrorOf(const std::string& path) {
  try {
    LoadScenario(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Extends, MergesMapsKeyByKeyAndReplacesScalarsAndLists) {
  const testing::TempDir tmp;
  tmp.Write("base.yaml", kBase);
  const std::string top = tmp.Write("top.yaml",
                                    "extends: base.yaml\n"
                                    "robot: {grasp_s: 3}\n"
                                    "jobs:\n"
                                    "  - {id: c, burst_s: 1}\n"
                                    "quantum_s: 5\n");
  const Scenario s = LoadScenario(top);
  EXPECT_EQ(s.name, "base");                             // kept from the base
  EXPECT_DOUBLE_EQ(s.limits.linear_speed_m_per_s, 0.2);  // kept: robot maps merge
  EXPECT_DOUBLE_EQ(s.limits.grasp_s, 3.0);               // replaced
  EXPECT_DOUBLE_EQ(s.quantum_s, 5.0);
  EXPECT_EQ(s.scheduler, "rr");
  ASSERT_EQ(s.objects.size(), 1u);  // the list replaced, not appended
  EXPECT_EQ(s.objects[0].resource.id, "c");
  EXPECT_EQ(s.source, top);
}

TEST(Extends, ChainsAndResolvesPathsFromTheFileThatWroteThem) {
  const testing::TempDir tmp;
  const std::string paper =
      (testing::SourceDir() / "experiments/scenarios/paper_setting1.yaml").string();
  std::filesystem::create_directories(tmp.path() / "a" / "b");
  // The middle file names the paper scenario by an absolute path; the top one names the middle
  // one relative to itself. The paper's demo folders resolve from experiments/scenarios.
  tmp.Write("a/middle.yaml", fmt::format("extends: {}\npreempt_at: segment_end\n", paper));
  const std::string top =
      tmp.Write("a/b/top.yaml", "extends: ../middle.yaml\nrobot: {release_s: 4}\n");
  const Scenario s = LoadScenario(top);
  const Scenario p = LoadScenario(paper);
  EXPECT_EQ(s.preempt_at, PreemptAt::kSegmentEnd);
  EXPECT_DOUBLE_EQ(s.limits.release_s, 4.0);
  EXPECT_DOUBLE_EQ(s.limits.grasp_s, p.limits.grasp_s);
  ASSERT_EQ(s.behaviors.size(), p.behaviors.size());
  EXPECT_EQ(s.behaviors[0].source, p.behaviors[0].source);
  // A behavior file named in the extending file resolves from that file's folder.
  std::filesystem::copy_file(testing::SourceDir() / "experiments/behaviors/pick_red.yaml",
                             tmp.path() / "a/b/red.yaml");
  const Scenario other = LoadScenario(
      tmp.Write("a/b/other.yaml", "extends: ../middle.yaml\nbehaviors:\n  - {file: red.yaml}\n"));
  ASSERT_EQ(other.behaviors.size(), 1u);
  EXPECT_EQ(other.behaviors[0].source, (tmp.path() / "a/b/red.yaml").string());
}

TEST(Extends, ErrorsNameTheFileAndLineThatHoldTheValue) {
  const testing::TempDir tmp;
  tmp.Write("bad_base.yaml", "name: b\n\n\nrobot: {grasp_s: -1}\njobs:\n  - {id: a, burst_s: 1}\n");
  const std::string top = tmp.Write("top.yaml", "extends: bad_base.yaml\nscheduler: fcfs\n");
  const std::string base_path = (tmp.path() / "bad_base.yaml").string();
  EXPECT_EQ(ErrorOf(top).rfind(base_path + ":4: field 'robot.grasp_s'", 0), 0u) << ErrorOf(top);
  tmp.Write("base.yaml", kBase);
  const std::string bad_top =
      tmp.Write("bad_top.yaml", "# a comment\nextends: base.yaml\nscheduler: lottery\n");
  EXPECT_EQ(ErrorOf(bad_top).rfind(bad_top + ":3: field 'scheduler'", 0), 0u) << ErrorOf(bad_top);
  const std::string bad_key = tmp.Write("bad_key.yaml", "extends: base.yaml\nspeed: 3\n");
  EXPECT_EQ(ErrorOf(bad_key).rfind(bad_key + ":2: field 'speed': unknown field", 0), 0u)
      << ErrorOf(bad_key);
  const std::string missing = tmp.Write("missing.yaml", "extends: nowhere.yaml\n");
  EXPECT_EQ(ErrorOf(missing).rfind(missing + ":1: field 'extends': scenario file", 0), 0u)
      << ErrorOf(missing);
  const std::string not_text = tmp.Write("list.yaml", "extends: [a, b]\n");
  EXPECT_EQ(ErrorOf(not_text).rfind(not_text + ":1: field 'extends'", 0), 0u) << ErrorOf(not_text);
}

TEST(Extends, RefusesCyclesAndLongChains) {
  const testing::TempDir tmp;
  const std::string a = tmp.Write("a.yaml", "extends: b.yaml\n");
  tmp.Write("b.yaml", "extends: a.yaml\n");
  EXPECT_NE(ErrorOf(a).find("a cycle of extends:"), std::string::npos) << ErrorOf(a);
  const std::string self = tmp.Write("self.yaml", "extends: self.yaml\n");
  EXPECT_NE(ErrorOf(self).find("a cycle of extends:"), std::string::npos) << ErrorOf(self);
  tmp.Write("c0.yaml", kBase);
  for (int i = 1; i <= 20; ++i)
    tmp.Write(fmt::format("c{}.yaml", i), fmt::format("extends: c{}.yaml\n", i - 1));
  EXPECT_NO_THROW(LoadScenario((tmp.path() / "c10.yaml").string()));
  EXPECT_NE(ErrorOf((tmp.path() / "c20.yaml").string()).find("more than 16 files"),
            std::string::npos);
}

}  // namespace
}  // namespace robosched
