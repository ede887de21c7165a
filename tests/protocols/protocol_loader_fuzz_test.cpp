// A bounded, seeded mutation fuzz of the protocol loader (it also runs under ASan + UBSan in
// CI): every mutated input either loads into a protocol that keeps the format's rules or fails
// with a ProtocolError. Any other exception, a crash or a sanitizer report fails the test.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "hsc/protocols/protocol_loader.hpp"
#include "protocols_test_util.hpp"

namespace hsc::protocols {
namespace {

using Json = nlohmann::json;

// Wall-clock bound on each fuzz loop (not a timing assertion: the loop stops early on a slow
// machine, and at least kMinimumRuns inputs are always tried).
constexpr auto kBudget = std::chrono::milliseconds(1500);
constexpr int kMaximumRuns = 20000;
constexpr int kMinimumRuns = 100;

std::vector<std::string> Seeds() {
  std::vector<std::string> seeds;
  for (const char* name : {"mig-study", "ocip-study", "demo"}) {
    std::ifstream in(test::SourcePath(std::string("assets/protocols/") + name + ".json"));
    std::stringstream text;
    text << in.rdbuf();
    seeds.push_back(text.str());
  }
  return seeds;
}

// The rules FORMAT.md promises of a loaded protocol, checked independently of the loader.
void ExpectValid(const Protocol& p, const std::string& input) {
  ASSERT_GE(p.groups.size(), 2u) << input;
  std::set<std::string> group_ids;
  for (const Group& g : p.groups) {
    EXPECT_GT(g.ratio, 0) << input;
    EXPECT_GT(g.target, 0) << input;
    EXPECT_TRUE(group_ids.insert(g.id).second) << input;
  }
  ASSERT_FALSE(p.sessions.empty()) << input;
  EXPECT_EQ(p.sessions[0].day_offset, 0) << input;
  for (std::size_t i = 0; i < p.sessions.size(); ++i) {
    const SessionSpec& s = p.sessions[i];
    EXPECT_LE(s.earliest_day, s.day_offset) << input;
    EXPECT_LE(s.day_offset, s.latest_day) << input;
    if (i > 0) {
      EXPECT_GT(s.earliest_day, p.sessions[i - 1].latest_day) << input;
    }
    ASSERT_FALSE(s.sets.empty()) << input;
    for (const SetSpec& set : s.sets) EXPECT_GT(set.trials, 0) << input;
  }
  EXPECT_GT(p.timing.trial_duration_s, 0.0) << input;
  EXPECT_GT(p.timing.countdown_s, 0.0) << input;
  EXPECT_GT(p.timing.rest_between_trials_s, 0.0) << input;
  EXPECT_GT(p.timing.rest_between_sets_s, 0.0) << input;
  for (const AssistanceEntry& e : p.assistance) {
    EXPECT_EQ(group_ids.count(e.group_id), 1u) << input;
    bool found = false;
    for (const SessionSpec& s : p.sessions) {
      for (const SetSpec& set : s.sets)
        found = found || (s.id == e.session_id && set.id == e.set_id);
    }
    EXPECT_TRUE(found) << input;
    if (e.assistance.shadow) {
      EXPECT_NE(e.assistance.shadow->kind, core::CriterionKind::kNone) << input;
    }
  }
  EXPECT_GT(p.controller.period_s, 0.0) << input;
  EXPECT_GE(p.controller.sac.horizon_s, p.controller.period_s) << input;
  EXPECT_GE(p.controller.handover.exit_theta_rad, p.controller.handover.enter_theta_rad) << input;
  EXPECT_EQ(p.metrics.sample_period_s, p.controller.period_s) << input;
  EXPECT_EQ(p.controller.lqr.q_theta, p.controller.cost.q_theta) << input;
  EXPECT_EQ(p.controller.lqr.r_control, p.controller.cost.r_control) << input;
  EXPECT_LE(p.eligibility.age_min_years, p.eligibility.age_max_years) << input;
}

enum class Outcome { kLoaded, kRefused, kUnexpected };

// Loads one input; anything but a valid protocol or a ProtocolError records a failure.
Outcome TryLoad(const std::string& input) {
  try {
    const Protocol p = ParseProtocol(input, "fuzz.json");
    ExpectValid(p, input);
    return Outcome::kLoaded;
  } catch (const ProtocolError& e) {
    EXPECT_FALSE(e.message().empty());
    return Outcome::kRefused;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception " << e.what() << " for input:\n" << input;
  }
  return Outcome::kUnexpected;
}

std::string MutateBytes(std::string text, std::mt19937_64& rng) {
  static const char* kTokens[] = {"0",
                                  "-1",
                                  "1e400",
                                  "null",
                                  "true",
                                  "\"\"",
                                  "[]",
                                  "{}",
                                  ",",
                                  "\"x\"",
                                  "99999999999999999999",
                                  "-0",
                                  "2.5",
                                  "\"\\u0000\""};
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int i = 0; i < edits && !text.empty(); ++i) {
    const std::size_t at = rng() % text.size();
    switch (rng() % 5) {
      case 0:
        text[at] = static_cast<char>(rng() % 256);
        break;
      case 1:
        text.erase(at, 1 + rng() % 16);
        break;
      case 2:
        text.insert(at, kTokens[rng() % (sizeof kTokens / sizeof kTokens[0])]);
        break;
      case 3: {
        const std::size_t from = rng() % text.size();
        text.insert(at, text.substr(from, 1 + rng() % 32));
        break;
      }
      default:
        text.resize(at);
        break;
    }
  }
  return text;
}

void CollectPointers(const Json& value, const Json::json_pointer& here,
                     std::vector<Json::json_pointer>* out) {
  out->push_back(here);
  if (value.is_object()) {
    for (const auto& item : value.items()) CollectPointers(item.value(), here / item.key(), out);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) CollectPointers(value[i], here / i, out);
  }
}

Json RandomValue(std::mt19937_64& rng) {
  switch (rng() % 12) {
    case 0:
      return 0;
    case 1:
      return -1;
    case 2:
      return 2.5;
    case 3:
      return 1e308;
    case 4:
      return "";
    case 5:
      return "set2";
    case 6:
      return true;
    case 7:
      return nullptr;
    case 8:
      return Json::array();
    case 9:
      return Json::object();
    case 10:
      return std::uint64_t{18446744073709551615u};
    default:
      return "mig";
  }
}

// Structure-aware: change, delete or add one node of a valid document.
std::string MutateStructure(const Json& document, std::mt19937_64& rng) {
  Json copy = document;
  std::vector<Json::json_pointer> pointers;
  CollectPointers(copy, Json::json_pointer(), &pointers);
  const Json::json_pointer target = pointers[rng() % pointers.size()];
  const int op = static_cast<int>(rng() % 4);
  if (op == 0 && !target.empty()) {
    Json& parent = copy[target.parent_pointer()];
    if (parent.is_object()) {
      parent.erase(target.back());
    } else {
      parent.erase(static_cast<std::size_t>(std::stoul(target.back())));
    }
  } else if (op == 1 && copy[target].is_object()) {
    copy[target]["unexpected_" + std::to_string(rng() % 3)] = RandomValue(rng);
  } else if (op == 2 && copy[target].is_array() && !copy[target].empty()) {
    copy[target].push_back(copy[target][rng() % copy[target].size()]);
  } else {
    copy[target] = RandomValue(rng);
  }
  return copy.dump(rng() % 2 == 0 ? -1 : 2);
}

struct FuzzCounts {
  int runs = 0;
  int loaded = 0;
  int refused = 0;
};

template <typename Mutate>
FuzzCounts FuzzLoop(std::uint64_t seed, Mutate mutate) {
  std::mt19937_64 rng(seed);
  const auto start = std::chrono::steady_clock::now();
  FuzzCounts counts;
  while (counts.runs < kMaximumRuns &&
         (counts.runs < kMinimumRuns || std::chrono::steady_clock::now() - start < kBudget)) {
    const Outcome outcome = TryLoad(mutate(rng));
    ++counts.runs;
    if (outcome == Outcome::kUnexpected || ::testing::Test::HasFailure()) break;
    ++(outcome == Outcome::kLoaded ? counts.loaded : counts.refused);
  }
  return counts;
}

TEST(ProtocolLoaderFuzz, ByteMutationsLoadOrFailWithAProtocolError) {
  const std::vector<std::string> seeds = Seeds();
  const FuzzCounts counts = FuzzLoop(20260101, [&](std::mt19937_64& rng) {
    return MutateBytes(seeds[rng() % seeds.size()], rng);
  });
  EXPECT_GE(counts.runs, kMinimumRuns);
  EXPECT_GT(counts.refused, 0);
  std::printf("byte mutations: %d inputs, %d loaded, %d refused\n", counts.runs, counts.loaded,
              counts.refused);
}

TEST(ProtocolLoaderFuzz, StructureMutationsLoadOrFailWithAProtocolError) {
  std::vector<Json> documents;
  for (const std::string& text : Seeds()) documents.push_back(Json::parse(text));
  const FuzzCounts counts = FuzzLoop(20260102, [&](std::mt19937_64& rng) {
    return MutateStructure(documents[rng() % documents.size()], rng);
  });
  EXPECT_GE(counts.runs, kMinimumRuns);
  // Both outcomes occur, so the mutations reach past the first check.
  EXPECT_GT(counts.loaded, 0);
  EXPECT_GT(counts.refused, 0);
  std::printf("structure mutations: %d inputs, %d loaded, %d refused\n", counts.runs, counts.loaded,
              counts.refused);
}

}  // namespace
}  // namespace hsc::protocols
