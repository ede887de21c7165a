#include "hsc/protocols/allocation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <type_traits>

#include "hsc/tests/support/temp_dir.hpp"
#include "protocols_test_util.hpp"

namespace hsc::protocols {
namespace {

using test::MakeProtocol;

const std::vector<StratificationFactor> kTwoFactors = {{"sex", {"female", "male"}},
                                                       {"site", {"a", "b", "c"}}};

std::map<std::string, std::vector<AllocationRow>> ByStratum(const AllocationTableData& t) {
  std::map<std::string, std::vector<AllocationRow>> out;
  for (const AllocationRow& r : t.rows) out[r.stratum].push_back(r);
  return out;
}

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos;
       at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

TEST(Allocation, StrataAreTheCombinationsOfLevelsFirstFactorSlowest) {
  EXPECT_EQ(Strata(MakeProtocol({1, 1})), std::vector<std::string>{"all"});
  EXPECT_EQ(Strata(MakeProtocol({1, 1}, kTwoFactors)),
            (std::vector<std::string>{"sex=female;site=a", "sex=female;site=b", "sex=female;site=c",
                                      "sex=male;site=a", "sex=male;site=b", "sex=male;site=c"}));
}

TEST(Allocation, StratumKeyNamesAMissingUnknownOrBadFactor) {
  const Protocol p = MakeProtocol({1, 1}, kTwoFactors);
  EXPECT_EQ(StratumKey(p, {{"site", "b"}, {"sex", "male"}}), "sex=male;site=b");
  EXPECT_EQ(StratumKey(MakeProtocol({1, 1}), {}), "all");
  const auto message = [&](const std::map<std::string, std::string>& levels) {
    try {
      StratumKey(p, levels);
    } catch (const AllocationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({{"sex", "male"}}),
            "stratification factor \"site\": missing; expected one of a, b, c");
  EXPECT_EQ(message({{"sex", "other"}, {"site", "a"}}),
            "stratification factor \"sex\": expected one of female, male, got \"other\"");
  EXPECT_EQ(message({{"sex", "male"}, {"site", "a"}, {"age", "old"}}),
            "stratification factor \"age\": not a factor of protocol test-protocol");
}

TEST(Allocation, SameSeedSameTableOtherSeedOtherTable) {
  const Protocol p = MakeProtocol({1, 2}, kTwoFactors);
  const AllocationTableData a = GenerateAllocationTable(p, 1234, 30, {3, 6, 9});
  EXPECT_EQ(a, GenerateAllocationTable(p, 1234, 30, {3, 6, 9}));
  EXPECT_NE(a.rows, GenerateAllocationTable(p, 1235, 30, {3, 6, 9}).rows);
}

TEST(Allocation, EveryStratumGetsWholeBlocksOfTheGivenSizes) {
  const Protocol p = MakeProtocol({3, 3, 2}, kTwoFactors);
  const std::vector<int> sizes = {8, 16, 24};
  const AllocationTableData t = GenerateAllocationTable(p, 99, 50, sizes);
  std::set<int> used;
  for (const auto& [stratum, rows] : ByStratum(t)) {
    EXPECT_GE(rows.size(), 50u) << stratum;
    EXPECT_LT(rows.size(), 50u + 24u) << stratum;
    std::map<int, int> block_rows;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(rows[i].position, static_cast<int>(i) + 1);
      EXPECT_NE(std::find(sizes.begin(), sizes.end(), rows[i].block_size), sizes.end());
      used.insert(rows[i].block_size);
      ++block_rows[rows[i].block];
    }
    for (const auto& [block, count] : block_rows) {
      const auto it = std::find_if(rows.begin(), rows.end(),
                                   [&](const AllocationRow& r) { return r.block == block; });
      EXPECT_EQ(count, it->block_size) << stratum << " block " << block;
    }
  }
  EXPECT_EQ(used.size(), sizes.size());
}

// After every complete block each group holds exactly its share; inside a block no group is
// further from its share than that block's own share allows.
TEST(Allocation, GroupsAreInRatioAfterEveryBlockAndWithinOneBlockBetween) {
  for (const std::vector<int>& ratio :
       {std::vector<int>{1, 2}, std::vector<int>{3, 3, 2}, std::vector<int>{1, 1}}) {
    const Protocol p = MakeProtocol(ratio, kTwoFactors);
    const int sum = RatioSum(p);
    for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
      const AllocationTableData t = GenerateAllocationTable(p, seed, 60, {sum, 2 * sum, 3 * sum});
      for (const auto& [stratum, rows] : ByStratum(t)) {
        std::vector<int> count(ratio.size(), 0);
        int allocated = 0;
        for (std::size_t i = 0; i < rows.size(); ++i) {
          ++count[static_cast<std::size_t>(rows[i].group_id[1] - '0')];
          ++allocated;
          const bool block_ends = i + 1 == rows.size() || rows[i + 1].block != rows[i].block;
          for (std::size_t g = 0; g < ratio.size(); ++g) {
            const double share = static_cast<double>(allocated) * ratio[g] / sum;
            if (block_ends) {
              EXPECT_EQ(count[g] * sum, allocated * ratio[g]) << stratum << " row " << i + 1;
            }
            const double block_share = static_cast<double>(rows[i].block_size) * ratio[g] / sum;
            EXPECT_LE(std::abs(count[g] - share), block_share) << stratum << " row " << i + 1;
          }
        }
      }
    }
  }
}

TEST(Allocation, BlockSizesMustBePositiveMultiplesOfTheRatioSum) {
  const Protocol p = MakeProtocol({1, 2});
  try {
    GenerateAllocationTable(p, 1, 10, {3, 4});
    FAIL() << "generated";
  } catch (const AllocationError& e) {
    EXPECT_STREQ(e.what(),
                 "block size 4: expected a positive multiple (at most 10000) of the ratio sum 3 "
                 "(g0:g1 = 1:2)");
  }
  EXPECT_THROW(GenerateAllocationTable(p, 1, 10, {}), AllocationError);
  EXPECT_THROW(GenerateAllocationTable(p, 1, 10, {0}), AllocationError);
  EXPECT_THROW(GenerateAllocationTable(p, 1, 10, {-3}), AllocationError);
  EXPECT_THROW(GenerateAllocationTable(p, 1, 0, {3}), AllocationError);
  Protocol empty = p;
  empty.groups.clear();
  EXPECT_THROW(GenerateAllocationTable(empty, 1, 10, {2}), AllocationError);
  EXPECT_THROW(ReadAllocationCsv(empty, "", "t.csv"), AllocationError);
}

// Per position i of a stratum's sequence, over many seeds, the groups' frequencies follow the
// ratio: a chi-square goodness-of-fit test per position, Bonferroni-corrected.
double SmallestPositionPValue(const std::vector<AllocationTableData>& tables, const Protocol& p,
                              int positions) {
  const int sum = RatioSum(p);
  double smallest = 1.0;
  for (int position = 1; position <= positions; ++position) {
    std::map<std::string, int> counts;
    int n = 0;
    for (const AllocationTableData& t : tables) {
      for (const AllocationRow& r : t.rows) {
        if (r.position == position) {
          ++counts[r.group_id];
          ++n;
        }
      }
    }
    double chi2 = 0.0;
    for (const Group& g : p.groups) {
      const double expected = static_cast<double>(n) * g.ratio / sum;
      const double d = counts[g.id] - expected;
      chi2 += d * d / expected;
    }
    const boost::math::chi_squared_distribution<double> dist(
        static_cast<double>(p.groups.size() - 1));
    smallest = std::min(smallest, boost::math::cdf(boost::math::complement(dist, chi2)));
  }
  return smallest;
}

TEST(Allocation, GroupFrequenciesPerPositionMatchTheRatio) {
  constexpr int kTables = 2000;
  constexpr int kPositions = 24;
  constexpr double kAlpha = 0.01;
  for (const auto& [ratio, sizes] :
       {std::pair{std::vector<int>{1, 2}, std::vector<int>{3, 6}},
        std::pair{std::vector<int>{3, 3, 2}, std::vector<int>{8, 16}},
        std::pair{std::vector<int>{1, 1}, std::vector<int>{2, 4, 6}}}) {
    const Protocol p = MakeProtocol(ratio);
    std::vector<AllocationTableData> tables;
    std::vector<AllocationTableData> unshuffled;
    for (int seed = 0; seed < kTables; ++seed) {
      tables.push_back(GenerateAllocationTable(p, 5000 + seed, kPositions, sizes));
      // The same blocks with each block sorted by group: what a generator that forgot to
      // shuffle would produce. The test must reject it.
      AllocationTableData sorted = tables.back();
      std::stable_sort(sorted.rows.begin(), sorted.rows.end(),
                       [](const AllocationRow& a, const AllocationRow& b) {
                         return a.block != b.block ? a.block < b.block : a.group_id < b.group_id;
                       });
      for (std::size_t i = 0; i < sorted.rows.size(); ++i)
        sorted.rows[i].position = static_cast<int>(i) + 1;
      unshuffled.push_back(std::move(sorted));
    }
    EXPECT_GT(SmallestPositionPValue(tables, p, kPositions), kAlpha / kPositions)
        << "ratio with " << ratio.size() << " groups";
    EXPECT_LT(SmallestPositionPValue(unshuffled, p, kPositions), kAlpha / kPositions);
  }
}

// The proportion of correct guesses of someone who always guesses the group furthest behind
// its share (ties split evenly, counted as the expected 1/k).
double GuessRate(const std::vector<int>& block_sizes, int tables, int allocations) {
  const Protocol p = MakeProtocol({1, 1});
  double correct = 0.0;
  int guesses = 0;
  for (int seed = 0; seed < tables; ++seed) {
    const AllocationTableData t =
        GenerateAllocationTable(p, 777000 + seed, allocations, block_sizes);
    int count0 = 0;
    int count1 = 0;
    for (int i = 0; i < allocations; ++i) {
      const bool is0 = t.rows[static_cast<std::size_t>(i)].group_id == "g0";
      if (count0 == count1) {
        correct += 0.5;
      } else if ((count0 < count1) == is0) {
        correct += 1.0;
      }
      ++guesses;
      (is0 ? count0 : count1) += 1;
    }
  }
  return correct / guesses;
}

TEST(Allocation, RandomBlockSizesMakeGuessingHarderThanFixedBlocksOfTwo) {
  constexpr int kTables = 2000;
  constexpr int kAllocations = 60;
  const double fixed_two = GuessRate({2}, kTables, kAllocations);
  const double random_sizes = GuessRate({2, 4, 6}, kTables, kAllocations);
  // Fixed blocks of two: the first of each pair is a coin flip, the second is certain.
  EXPECT_DOUBLE_EQ(fixed_two, 0.75);
  EXPECT_LT(random_sizes, 0.72);
  EXPECT_LT(random_sizes, fixed_two);
  EXPECT_GT(random_sizes, 0.6);
  std::printf("guess rate: fixed blocks of 2 %.4f, blocks from {2,4,6} %.4f\n", fixed_two,
              random_sizes);
}

TEST(Allocation, CsvRoundTripsWithAHeaderAndWithoutTheSeed) {
  const Protocol p = MakeProtocol({1, 2}, kTwoFactors);
  constexpr std::uint64_t kSeed = 918273645546372819u;
  const AllocationTableData t = GenerateAllocationTable(p, kSeed, 12, {3, 6});
  const std::string csv = WriteAllocationCsv(t);
  EXPECT_EQ(csv.rfind("protocol_id,stratum,position,block,block_size,group\n", 0), 0u);
  EXPECT_EQ(csv.find(std::to_string(kSeed)), std::string::npos);
  EXPECT_EQ(ReadAllocationCsv(p, csv, "table.csv"), t);
  EXPECT_EQ(ReadAllocationCsv(p, ReplaceAll(csv, "\n", "\r\n"), "table.csv"), t);
  const std::size_t lines = static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n'));
  EXPECT_EQ(lines, t.rows.size() + 1);
}

TEST(AllocationFaults, ATableWithAByteOrderMarkIsRefusedNamingTheMark) {
  const Protocol p = MakeProtocol({1, 1});
  const std::string csv = WriteAllocationCsv(GenerateAllocationTable(p, 5, 8, {2, 4}));
  try {
    ReadAllocationCsv(p, "\xEF\xBB\xBF" + csv, "table.csv");
    FAIL() << "a table with a byte-order mark was read";
  } catch (const AllocationError& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("table.csv:1: expected UTF-8 without a byte-order mark", 0), 0u)
        << e.what();
  }
}

TEST(Allocation, TheHashIsSha256OfTheCanonicalCsvWhateverTheLineEnds) {
  const Protocol p = MakeProtocol({1, 1});
  const AllocationTableData t = GenerateAllocationTable(p, 5, 8, {2, 4});
  const std::string csv = WriteAllocationCsv(t);
  // Independent reader: coreutils' sha256sum over the written file.
  const hsc::test::TempDir dir;
  const std::string path = (dir / "table.csv").string();
  std::ofstream(path, std::ios::binary) << csv;
  FILE* pipe = popen(("sha256sum '" + path + "'").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char digest[65] = {};
  const std::size_t read = std::fread(digest, 1, 64, pipe);
  pclose(pipe);
  ASSERT_EQ(read, 64u);
  EXPECT_EQ(AllocationTableSha256(t), std::string(digest));
  EXPECT_EQ(AllocationTable::Import(p, csv, "a.csv").sha256(), std::string(digest));
  EXPECT_EQ(AllocationTable::Import(p, ReplaceAll(csv, "\n", "\r\n"), "b.csv").sha256(),
            std::string(digest));
  const AllocationTableData other = GenerateAllocationTable(p, 6, 8, {2, 4});
  EXPECT_NE(AllocationTableSha256(other), AllocationTableSha256(t));
}

std::string CsvError(const Protocol& p, const std::string& csv) {
  try {
    ReadAllocationCsv(p, csv, "t.csv");
  } catch (const AllocationError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Allocation, ABrokenTableIsRefusedWithLineColumnAndExpectation) {
  const Protocol p = MakeProtocol({1, 1});
  const std::string header = "protocol_id,stratum,position,block,block_size,group\n";
  const std::string good = header +
                           "test-protocol,all,1,1,2,g1\n"
                           "test-protocol,all,2,1,2,g0\n";
  EXPECT_EQ(CsvError(p, good), "no error");
  EXPECT_EQ(CsvError(p, ""),
            "t.csv:1: expected the header \"protocol_id,stratum,position,block,block_size,group\", "
            "got an empty file");
  EXPECT_EQ(CsvError(p, "stratum,group\n"),
            "t.csv:1: expected the header \"protocol_id,stratum,position,block,block_size,group\"");
  EXPECT_EQ(
      CsvError(p, header + "other,all,1,1,2,g1\n"),
      "t.csv:2: column protocol_id: expected \"test-protocol\" (the protocol's id), got \"other\"");
  EXPECT_EQ(CsvError(p, header + "test-protocol,some,1,1,2,g1\n"),
            "t.csv:2: column stratum: expected a stratum of protocol test-protocol, got \"some\"");
  EXPECT_EQ(CsvError(p, header + "test-protocol,all,2,1,2,g1\n"),
            "t.csv:2: column position: expected 1, got \"2\"");
  EXPECT_EQ(
      CsvError(p, header + "test-protocol,all,1,1,3,g1\n"),
      "t.csv:2: column block_size: expected a positive multiple of the ratio sum 2, got \"3\"");
  EXPECT_EQ(CsvError(p, header + "test-protocol,all,1,1,2,g7\n"),
            "t.csv:2: column group: expected one of g0, g1, got \"g7\"");
  EXPECT_EQ(CsvError(p, header + "test-protocol,all,1,1,2\n"),
            "t.csv:2: expected 6 comma-separated fields, got 5");
  EXPECT_EQ(CsvError(p, header + "test-protocol,all,1,1,2,g1\ntest-protocol,all,2,1,2,g1\n"),
            "t.csv:3: column group: expected block 1 of stratum all to hold 1 of group g0 (g0:g1 = "
            "1:1), got 0");
  EXPECT_EQ(CsvError(p, header + "test-protocol,all,1,1,2,g1\n"),
            "t.csv:2: column block: expected block 1 of stratum all to have 2 rows, got 1");
  EXPECT_EQ(CsvError(p, header + "test-protocol,all,1,1,2,g1\n\ntest-protocol,all,2,1,2,g0\n"),
            "t.csv:3: expected a row, got an empty line");
  EXPECT_EQ(CsvError(p, good + "test-protocol,all,3,3,2,g0\n"),
            "t.csv:4: column block: expected 1 or 2, got \"3\"");
  const Protocol stratified = MakeProtocol({1, 1}, {{"sex", {"female", "male"}}});
  EXPECT_EQ(CsvError(stratified, header + "test-protocol,sex=female,1,1,2,g1\n"
                                          "test-protocol,sex=female,2,1,2,g0\n"),
            "t.csv: expected rows for every stratum; none for sex=male");
}

TEST(Allocation, TheImportedTableRevealsOneRowAtATimeInOrder) {
  const Protocol p = MakeProtocol({1, 2}, {{"sex", {"female", "male"}}});
  const AllocationTableData data = GenerateAllocationTable(p, 31, 6, {3, 6});
  AllocationTable table = AllocationTable::Import(p, WriteAllocationCsv(data), "t.csv");
  EXPECT_EQ(table.protocol_id(), "test-protocol");
  const auto rows = ByStratum(data);
  // Interleaved strata: each stratum's own sequence, unaffected by the other's.
  for (int i = 0; i < 6; ++i) {
    for (const char* stratum : {"sex=male", "sex=female"}) {
      EXPECT_EQ(table.RevealedCount(stratum), i);
      const RevealedAllocation r = table.RevealNext(stratum);
      EXPECT_EQ(r.stratum, stratum);
      EXPECT_EQ(r.position, i + 1);
      EXPECT_EQ(r.group_id, rows.at(stratum)[static_cast<std::size_t>(i)].group_id);
    }
  }
}

TEST(Allocation, RunningOutOfRowsIsAClearError) {
  const Protocol p = MakeProtocol({1, 1});
  AllocationTable table = AllocationTable::Import(
      p, WriteAllocationCsv(GenerateAllocationTable(p, 3, 2, {2})), "t.csv");
  table.RevealNext("all");
  table.RevealNext("all");
  try {
    table.RevealNext("all");
    FAIL() << "revealed a third row";
  } catch (const AllocationError& e) {
    EXPECT_STREQ(e.what(),
                 "allocation table of test-protocol: stratum all has no rows left after 2 "
                 "allocations; the statistician must issue a larger table");
  }
  EXPECT_EQ(table.RevealedCount("all"), 2);
  EXPECT_THROW(table.RevealNext("nowhere"), AllocationError);
}

TEST(Allocation, ImportResumesAfterTheRowsAlreadyRevealed) {
  const Protocol p = MakeProtocol({1, 1});
  const AllocationTableData data = GenerateAllocationTable(p, 8, 10, {2, 4});
  const std::string csv = WriteAllocationCsv(data);
  AllocationTable table = AllocationTable::Import(p, csv, "t.csv", {{"all", 3}});
  const RevealedAllocation r = table.RevealNext("all");
  EXPECT_EQ(r.position, 4);
  EXPECT_EQ(r.group_id, data.rows[3].group_id);
  EXPECT_THROW(AllocationTable::Import(p, csv, "t.csv", {{"all", -1}}), AllocationError);
  EXPECT_THROW(AllocationTable::Import(p, csv, "t.csv", {{"all", 99}}), AllocationError);
  EXPECT_THROW(AllocationTable::Import(p, csv, "t.csv", {{"elsewhere", 1}}), AllocationError);
}

// The concealed table cannot be copied (a copy would be a second cursor over the same rows).
static_assert(!std::is_copy_constructible_v<AllocationTable>);
static_assert(!std::is_copy_assignable_v<AllocationTable>);

}  // namespace
}  // namespace hsc::protocols
