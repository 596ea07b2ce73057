// `robosched robot`: the joint table, forward kinematics as JSON, and the error exit codes,
// driven through the built executable.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliRun Robot(const std::string& args) {
  // Per process: CTest runs the tests of this file in parallel.
  const std::string tag = std::to_string(::getpid());
  const fs::path out = fs::temp_directory_path() / ("robosched_robot_cli_test." + tag + ".out");
  const fs::path err = fs::temp_directory_path() / ("robosched_robot_cli_test." + tag + ".err");
  const std::string cmd =
      std::string(ROBOSCHED_CLI) + " robot " + args + " > " + out.string() + " 2> " + err.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
}

std::string DefaultUrdf() {
  return std::string(ROBOSCHED_SOURCE_DIR) + "/experiments/robots/kuka_lwr4/kuka_lwr4.urdf";
}

/// A strict JSON syntax check (RFC 8259 values), enough to prove the output is one object.
class JsonChecker {
 public:
  explicit JsonChecker(const std::string& s) : s_(s) {}
  bool OneObject() {
    Ws();
    if (Peek() != '{' || !Value()) return false;
    Ws();
    return i_ == s_.size();
  }

 private:
  char Peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void Ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool Lit(const char* w) {
    const std::string word(w);
    if (s_.compare(i_, word.size(), word) != 0) return false;
    i_ += word.size();
    return true;
  }
  bool String() {
    if (Peek() != '"') return false;
    for (++i_; i_ < s_.size(); ++i_) {
      if (s_[i_] == '\\') {
        ++i_;
      } else if (s_[i_] == '"') {
        ++i_;
        return true;
      } else if (static_cast<unsigned char>(s_[i_]) < 0x20) {
        return false;
      }
    }
    return false;
  }
  bool Number() {
    static const std::regex num(R"(-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?)");
    std::smatch m;
    const std::string rest = s_.substr(i_, 40);
    if (!std::regex_search(rest, m, num, std::regex_constants::match_continuous)) return false;
    i_ += static_cast<std::size_t>(m.length(0));
    return true;
  }
  bool Value() {
    Ws();
    const char c = Peek();
    if (c == '{') {
      ++i_;
      Ws();
      if (Peek() == '}') return ++i_, true;
      for (;;) {
        Ws();
        if (!String()) return false;
        Ws();
        if (Peek() != ':') return false;
        ++i_;
        if (!Value()) return false;
        Ws();
        if (Peek() == '}') return ++i_, true;
        if (Peek() != ',') return false;
        ++i_;
      }
    }
    if (c == '[') {
      ++i_;
      Ws();
      if (Peek() == ']') return ++i_, true;
      for (;;) {
        if (!Value()) return false;
        Ws();
        if (Peek() == ']') return ++i_, true;
        if (Peek() != ',') return false;
        ++i_;
      }
    }
    if (c == '"') return String();
    if (c == 't') return Lit("true");
    if (c == 'f') return Lit("false");
    if (c == 'n') return Lit("null");
    return Number();
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

std::vector<double> NumberArray(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": \\[([^\\]]*)\\]");
  std::smatch m;
  std::vector<double> out;
  if (!std::regex_search(json, m, re)) return out;
  std::stringstream ss(m[1].str());
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stod(item));
  return out;
}

TEST(RobotCli, JointTableWithUnits) {
  const CliRun r = Robot(DefaultUrdf());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("robot 'kuka_lwr4'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("7 movable joints"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lwr_joint_1"), std::string::npos);
  EXPECT_NE(r.out.find("-2.9671 rad (-170.0 deg)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3.560 rad/s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tool/TCP link 'tcp'"), std::string::npos) << r.out;
}

TEST(RobotCli, ForwardKinematicsAsJson) {
  // j2 = 30, j4 = 60, j6 = 90 deg: the TCP points down, forearm horizontal.
  const CliRun r = Robot(DefaultUrdf() + " --fk 0,0.5235987755982988,0,1.0471975511965976,0," +
                         "1.5707963267948966,0 --format json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(JsonChecker(r.out).OneObject()) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("\"link\": \"tcp\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(R"({"name": "lwr_joint_1", "type": "revolute", "lower": -2.96706)"),
            std::string::npos)
      << r.out;
  const auto p = NumberArray(r.out, "position");
  ASSERT_EQ(p.size(), 3u) << r.out;
  EXPECT_NEAR(p[0], 0.2 + 0.39, 1e-9);
  EXPECT_NEAR(p[1], 0.0, 1e-9);
  EXPECT_NEAR(p[2], 0.31 + 0.4 * std::sqrt(3.0) / 2 - 0.198, 1e-9);
  const auto q = NumberArray(r.out, "orientation");
  ASSERT_EQ(q.size(), 4u) << r.out;
  EXPECT_NEAR(std::abs(q[1]), 1.0, 1e-9);  // (0, 1, 0, 0): pointing down.
  EXPECT_NEAR(q[0], 0.0, 1e-9);
}

TEST(RobotCli, NamedLinkAndNegativeValues) {
  const CliRun r = Robot(DefaultUrdf() +
                         " --fk=-1.5707963267948966,1.5707963267948966,0,0,0,0,0 --link "
                         "lwr_link_7 --format json");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(JsonChecker(r.out).OneObject()) << r.out;
  EXPECT_NE(r.out.find("\"link\": \"lwr_link_7\""), std::string::npos);
  const auto p = NumberArray(r.out, "position");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0], 0.0, 1e-9);
  EXPECT_NEAR(p[1], -0.868, 1e-9);  // j1 = -90 deg, folded horizontal: 0.40 + 0.39 + 0.078.
  EXPECT_NEAR(p[2], 0.31, 1e-9);
  const CliRun text = Robot(DefaultUrdf() + " --fk 0,0,0,0,0,0,0");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("position [m]"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("1.298000"), std::string::npos) << text.out;
}

TEST(RobotCli, ThirdPartyRobotWarningsGoToStderr) {
  if (!std::filesystem::exists(std::string(ROBOSCHED_SHARED_DIR) + "/robots"))
    GTEST_SKIP() << "third-party robots not found (configure with -DROBOSCHED_SHARED_DIR=...)";

  const CliRun r = Robot(std::string(ROBOSCHED_SHARED_DIR) +
                         "/robots/franka_panda_pybullet/panda.urdf --format json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(JsonChecker(r.out).OneObject()) << r.out;
  EXPECT_NE(r.out.find("\"panda_finger_joint1\", \"type\": \"prismatic\""), std::string::npos);
  EXPECT_NE(r.err.find("warning"), std::string::npos);
}

TEST(RobotCli, BadInputExitsWithCode2) {
  const CliRun few = Robot(DefaultUrdf() + " --fk 0,0,0");
  EXPECT_EQ(few.code, 2);
  EXPECT_NE(few.err.find("7 movable joints, got 3"), std::string::npos) << few.err;
  const CliRun nan = Robot(DefaultUrdf() + " --fk 0,0,abc,0,0,0,0");
  EXPECT_EQ(nan.code, 2);
  EXPECT_NE(nan.err.find("'abc' is not a finite number"), std::string::npos) << nan.err;
  const CliRun link = Robot(DefaultUrdf() + " --fk 0,0,0,0,0,0,0 --link nope");
  EXPECT_EQ(link.code, 2);
  EXPECT_NE(link.err.find("--link 'nope'"), std::string::npos) << link.err;
  const CliRun missing = Robot("/nonexistent_dir/robot.urdf");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("/nonexistent_dir/robot.urdf"), std::string::npos) << missing.err;
  EXPECT_TRUE(few.out.empty() && nan.out.empty() && link.out.empty());
}

TEST(RobotCli, HelpDescribesUnits) {
  const CliRun r = Robot("--help");
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("radians"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(w, x, y, z)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rad/s"), std::string::npos) << r.out;
}

}  // namespace
