#include "hsc/storage/csv_writer.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::storage {
namespace {

using hsc::test::TempDir;

TEST(CsvWriter, FollowsRfc4180QuotingAndCrlf) {
  TempDir dir("hsc-storage");
  {
    CsvWriter csv(dir / "a.csv", {"name", "value", "note"});
    csv.Text("plain").Number(1.5).Text("a, b");
    csv.EndRow();
    csv.Text("say \"hi\"").Number(std::nullopt).Text("two\nlines");
    csv.EndRow();
    csv.Empty().Integer(-42).Text("cr\r");
    csv.EndRow();
    csv.Close();
  }
  std::ifstream in(dir / "a.csv", std::ios::binary);
  const std::string text(std::istreambuf_iterator<char>(in), {});
  EXPECT_EQ(text,
            "name,value,note\r\n"
            "plain,1.5,\"a, b\"\r\n"
            "\"say \"\"hi\"\"\",,\"two\nlines\"\r\n"
            ",-42,\"cr\r\"\r\n");
}

TEST(CsvWriter, NumbersReadBackToTheSameDouble) {
  std::mt19937_64 random(20261214);
  std::uniform_real_distribution<double> uniform(-1e3, 1e3);
  for (int i = 0; i < 10000; ++i) {
    const double value = i % 2 == 0 ? uniform(random) : std::ldexp(uniform(random), i % 600 - 300);
    const std::string text = ShortestDouble(value);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
  }
  EXPECT_EQ(ShortestDouble(0.1), "0.1");
  EXPECT_EQ(ShortestDouble(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(ShortestDouble(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(CsvWriter, FileThatCannotBeCreatedIsNamed) {
  TempDir dir("hsc-storage");
  try {
    CsvWriter csv(dir / "missing" / "a.csv", {"x"});
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("a.csv"), std::string::npos);
  }
}

TEST(CsvWriterDeathTest, RowWithWrongFieldCountAborts) {
  TempDir dir("hsc-storage");
  EXPECT_DEATH(
      {
        CsvWriter csv(dir / "a.csv", {"x", "y"});
        csv.Number(1.0);
        csv.EndRow();
      },
      "row has 1 fields, header has 2");
}

}  // namespace
}  // namespace hsc::storage
