// A top-level list read as a FlatList (yaml::LoadTextWithList): the direct scan of one-line
// flow maps and yaml-cpp's nodes give the same items, lines, values and errors, on seeded random
// documents mixing the forms the scan reads with the forms it leaves to yaml-cpp.
#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robosched/behaviors/yaml_fields.hpp"
#include "robosched/sim/scenario.hpp"

namespace robosched {
namespace {

struct Outcome {
  std::string error;  // InputError::what(), empty when the text was read
  std::optional<yaml::FlatList> list;
  std::string rest;  // the document without the list, emitted
  YAML::Node root;   // what the list's texts may point into
};

/// The document emitted without its `jobs` key.
std::string EmitWithoutJobs(const YAML::Node& root) {
  YAML::Node copy = YAML::Clone(root);
  if (copy.IsMap()) copy.remove("jobs");
  YAML::Emitter e;
  e << copy;
  return e.c_str();
}

Outcome Scanned(const std::string& text) {
  Outcome o;
  try {
    const yaml::ListDocument doc = yaml::LoadTextWithList(text, "t.yaml", "jobs");
    o.root = doc.root;
    o.list = doc.list;
    o.rest = EmitWithoutJobs(doc.root);
  } catch (const InputError& e) {
    o.error = e.what();
  }
  return o;
}

Outcome ThroughNodes(const std::string& text) {
  Outcome o;
  try {
    const YAML::Node root = yaml::LoadText(text, "t.yaml");
    o.root = root;
    if (root.IsMap()) {
      const YAML::Node& r = root;
      if (const YAML::Node v = r["jobs"]) o.list = yaml::ReadFlatList(v);
    }
    o.rest = EmitWithoutJobs(root);
  } catch (const InputError& e) {
    o.error = e.what();
  }
  return o;
}

void ExpectSame(const Outcome& a, const Outcome& b, const std::string& text) {
  SCOPED_TRACE(text);
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.rest, b.rest);
  ASSERT_EQ(a.list.has_value(), b.list.has_value());
  if (!a.list) return;
  const yaml::FlatList& x = *a.list;
  const yaml::FlatList& y = *b.list;
  EXPECT_EQ(x.line, y.line);
  EXPECT_EQ(x.is_sequence, y.is_sequence);
  ASSERT_EQ(x.items.size(), y.items.size());
  for (std::size_t i = 0; i < x.items.size(); ++i) {
    const auto& p = x.items[i];
    const auto& q = y.items[i];
    EXPECT_EQ(p.line, q.line) << "item " << i;
    EXPECT_EQ(p.is_map, q.is_map) << "item " << i;
    ASSERT_EQ(p.count, q.count) << "item " << i;
    for (std::size_t k = 0; k < p.count; ++k) {
      const auto& e = x.entries[p.first + k];
      const auto& f = y.entries[q.first + k];
      EXPECT_EQ(e.key, f.key);
      EXPECT_EQ(e.key_line, f.key_line);
      EXPECT_EQ(e.kind, f.kind) << e.key;
      if (e.kind == yaml::FlatList::Kind::kScalar) {
        EXPECT_EQ(e.value.text, f.value.text);
      }
      EXPECT_EQ(e.value.line, f.value.line) << e.key;
    }
  }
}

/// splitmix64: a seeded, portable stream.
struct Rng {
  std::uint64_t s;
  std::uint64_t Next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::size_t Below(std::size_t n) { return static_cast<std::size_t>(Next() % n); }
  template <typename T, std::size_t N>
  const T& Pick(const T (&options)[N]) {
    return options[Below(N)];
  }
};

/// A random document: mostly lines the scan reads, with now and then something it does not
/// (quotes, nulls, nested values, block maps, tabs, repeated keys, bad trailers, ...).
std::string RandomDocument(Rng& rng) {
  static const char* const kPrefixes[] = {
      "",      "name: t\n",        "scheduler: rr\nquantum_s: 1\n",
      "# c\n", "%YAML 1.2\n---\n", "name: |\n  text\n"};
  static const char* const kHeaders[] = {"jobs:\n",    "jobs:\n",   "jobs:  # jobs\n",
                                         "jobs: []\n", "jobs:#x\n", "jobs: !!seq\n",
                                         "jobs: &a\n", "jobs:\r\n", "jobs :\n"};
  static const char* const kKeys[] = {"id",    "arrival_s", "burst_s", "priority",
                                      "burst", "null",      "x-y",     "a.b"};
  static const char* const kValues[] = {
      "1.5", "0",     "-3",  "1e3",    "2.5E-2", ".nan",  "null", "Null",  "~",
      "'q'", "\"q\"", "",    "{a: 1}", "[1, 2]", "&x 1",  "*x",   "-",     "--1",
      "+2",  "j7",    "a b", "1:2",    "x#y",    "1_000", "true", "-.inf", "é"};
  static const char* const kSeparators[] = {", ", ",", " , ", ",  "};
  static const char* const kTrailers[] = {"", "", "  # c", "#c", " x", " ", "\r", "\t"};
  static const char* const kSuffixes[] = {
      "",      "scheduler: ps\n", "...\n",         "---\nb: 1\n", "  bad: indent\n",
      "- x\n", "jobs: []\n",      "name: again\n", "# end\n"};
  // Half the documents are tame: only forms the scan reads (their errors come later, from the
  // field readers).
  const bool wild = rng.Below(2) == 0;
  std::string t = rng.Pick(kPrefixes);
  t += wild ? rng.Pick(kHeaders) : kHeaders[rng.Below(3)];
  const std::size_t indent = rng.Below(4) == 0 ? 0 : 2 * (1 + rng.Below(2));
  const std::size_t n = wild ? rng.Below(6) : 1 + rng.Below(6);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = wild ? rng.Below(40) : 6;
    if (r == 0) {
      t += "\n";
      continue;
    }
    if (r == 1) {
      t.append(rng.Below(3), ' ').append("# comment\n");
      continue;
    }
    if (r == 2) {
      t.append(indent, ' ').append("- id: b").append(std::to_string(i)).append("\n");
      t.append(indent + 2, ' ').append("burst_s: 1\n");
      continue;
    }
    if (r == 3) {
      t += "\t\n";
      continue;
    }
    std::string line(r == 4 ? indent + 1 : indent, ' ');
    line += "- {";
    if (r == 5) line += ' ';
    const std::size_t fields = rng.Below(5);
    for (std::size_t f = 0; f < fields; ++f) {
      if (f > 0) line += rng.Pick(kSeparators);
      const bool plain = !wild || rng.Below(4) != 0;
      line += !wild ? kKeys[f % 4] : plain ? kKeys[rng.Below(4)] : rng.Pick(kKeys);
      line += wild && rng.Below(10) == 0 ? " : " : ": ";
      if (rng.Below(3) != 0 && f == 0) {
        line.append("j").append(std::to_string(i));
      } else if (!wild || rng.Below(3) != 0) {
        line.append(std::to_string(rng.Below(100))).append(".5");
      } else {
        line += rng.Pick(kValues);
      }
    }
    line += wild && rng.Below(15) == 0 ? ",}" : "}";
    line += rng.Below(3) == 0 ? (wild ? rng.Pick(kTrailers) : kTrailers[2]) : "";
    t.append(line).append(rng.Below(20) == 0 ? "\r\n" : "\n");
  }
  static const char* const kTameSuffixes[] = {"", "scheduler: ps\n", "...\n", "# end\n"};
  t += wild ? rng.Pick(kSuffixes) : rng.Pick(kTameSuffixes);
  return t;
}

TEST(FlatList, ScanAndNodesAgreeOnRandomDocuments) {
  Rng rng{2024};
  int scanned = 0;
  for (int k = 0; k < 3000; ++k) {
    const std::string text = RandomDocument(rng);
    const Outcome a = Scanned(text);
    const Outcome b = ThroughNodes(text);
    ExpectSame(a, b, text);
    // Read by the scan: the list has items while the document holds null in its place.
    const YAML::Node& root = a.root;
    if (a.error.empty() && a.list && !a.list->items.empty() && root["jobs"].IsNull()) ++scanned;
    if (HasFailure()) break;
  }
  EXPECT_GT(scanned, 1000);  // the random documents exercise the direct scan, not only yaml-cpp
}

TEST(FlatList, KeepsLinesAfterTheList) {
  const std::string text =
      "jobs:\n  - {id: a, burst_s: 1}\n\n  - {id: b, burst_s: 2}  # two\nscheduler: rr\n"
      "quantum_s: soon\n";
  const yaml::ListDocument doc = yaml::LoadTextWithList(text, "t.yaml", "jobs");
  ASSERT_TRUE(doc.list);
  EXPECT_EQ(doc.list->line, 2);
  ASSERT_EQ(doc.list->items.size(), 2u);
  EXPECT_EQ(doc.list->items[1].line, 4);
  EXPECT_EQ(yaml::Line(doc.root["quantum_s"]), 6);
  try {
    (void)ParseScenario(text, "t.yaml", ".");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 6);
    EXPECT_EQ(e.field(), "quantum_s");
  }
}

TEST(FlatList, ScenarioJobsReadTheSameEitherWay) {
  // The same jobs once as one-line flow maps (scanned) and once as block maps (yaml-cpp).
  std::string flow = "scheduler: fcfs\njobs:\n";
  std::string block = "scheduler: fcfs\njobs:\n";
  for (int i = 0; i < 50; ++i) {
    const std::string id = std::to_string(i);
    const std::string arrival = std::to_string(i * 7 % 13);
    const std::string burst = std::to_string(1 + i % 5);
    const std::string priority = std::to_string(i % 3 - 1);
    flow.append("  - {id: j").append(id).append(", arrival_s: ").append(arrival);
    flow.append(".25, burst_s: ").append(burst).append("e-1, priority: ").append(priority);
    flow.append("}\n");
    block.append("  - id: j").append(id).append("\n    arrival_s: ").append(arrival);
    block.append(".25\n    burst_s: ").append(burst).append("e-1\n    priority: ");
    block.append(priority).append("\n");
  }
  const Scenario a = ParseScenario(flow, "a.yaml", ".");
  const Scenario b = ParseScenario(block, "b.yaml", ".");
  ASSERT_EQ(a.behaviors.size(), 50u);
  ASSERT_EQ(b.behaviors.size(), 50u);
  ASSERT_EQ(a.objects.size(), 50u);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(a.behaviors[i].behavior->name(), b.behaviors[i].behavior->name());
    EXPECT_EQ(a.behaviors[i].priority, b.behaviors[i].priority);
    EXPECT_EQ(a.behaviors[i].priority, static_cast<int>(i % 3) - 1);
    const auto& ta = a.behaviors[i].behavior->transitions();
    const auto& tb = b.behaviors[i].behavior->transitions();
    ASSERT_EQ(ta.size(), 1u);
    ASSERT_EQ(tb.size(), 1u);
    EXPECT_EQ(*ta[0].action.fixed_duration_s, *tb[0].action.fixed_duration_s);
    EXPECT_EQ(*ta[0].action.fixed_duration_s, std::stod(std::to_string(1 + i % 5) + "e-1"));
    EXPECT_EQ(ta[0].conditions.size(), tb[0].conditions.size());
    EXPECT_EQ(a.objects[i].resource.id, b.objects[i].resource.id);
    EXPECT_EQ(a.objects[i].resource.features, b.objects[i].resource.features);
    EXPECT_EQ(a.objects[i].arrival_s, b.objects[i].arrival_s);
  }
}

TEST(FlatList, ErrorsInScannedJobsNameLineAndField) {
  struct Case {
    std::string text;
    int line;
    std::string field, part;
  };
  const std::vector<Case> cases = {
      {"jobs:\n  - {id: a, burst_s: 1}\n  - {id: b, burst_s: 1e400}\n", 3, "jobs[1].burst_s",
       "expected a number"},
      {"jobs:\n  - {id: a, burst_s: 1}\n  - {id: b, burst_s: 4e9}\n", 3, "jobs[1].burst_s",
       "at most"},
      {"jobs:\n  - {id: a, burst_s: 1}\n  - {id: b, burst_s: null}\n", 3, "jobs[1].burst_s",
       "missing required field"},
      {"jobs:\n  - {id: a, arrival_s: null, burst_s: 1}\n", 2, "jobs[0].arrival_s",
       "expected a number"},
      {"jobs:\n  - {id: a, burst_s: 1, priority: 1.5}\n", 2, "jobs[0].priority",
       "expected an integer in [-1e9, 1e9], got '1.5'"},
      {"jobs:\n  - {id: a, burst_s: 1}\n\n  - {id: a, burst_s: 2}\n", 4, "jobs[1].id",
       "job id 'a' used twice"},
      {"jobs:\n  - {id: a, burst_s: 1, colour: red}\n", 2, "jobs[0].colour",
       "unknown field; expected one of: id, arrival_s, burst_s, priority"},
      {"jobs:\n  - {id: a, burst_s: 1, id: b}\n", 2, "jobs[0].id", "given twice in one map"},
      {"jobs:\n  - {burst_s: 1}\n", 2, "jobs[0].id", "missing required field"},
      {"name: x\njobs:\n  - {id: a, burst_s: 1}\nname: y\n", 4, "name", "given twice"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    try {
      (void)ParseScenario(c.text, "bad.yaml", ".");
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.yaml");
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.field(), c.field) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.part), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace robosched
