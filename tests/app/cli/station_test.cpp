#include "hsc/app/cli/station.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "hsc/base/sha256.hpp"
#include "hsc/protocols/protocol_loader.hpp"
#include "hsc/storage/database.hpp"
#include "station_fixture.hpp"

namespace hsc::app {
namespace {

std::string DemoText() {
  std::ifstream in(test::DemoProtocol(), std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The demo protocol as files spelled the RMS variant before the format took core's spellings.
std::string WithRetiredRmsSpelling() {
  std::string text = DemoText();
  const std::string current = "\"rms_variant\": \"angle-only\"";
  const std::size_t at = text.find(current);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, current.size(), "\"rms_variant\": \"angle\"");
  return text;
}

TEST(Station, TheOnlyStudyIsLoadedWithItsProtocol) {
  test::Station station;
  storage::Database db = OpenStation(station.db, "test");
  const StudyContext context = LoadStudy(db, "");
  EXPECT_EQ(context.protocol, protocols::LoadProtocolFile(test::DemoProtocol()));
  EXPECT_EQ(context.study.protocol_sha256, base::Sha256Hex(DemoText()));
  EXPECT_THROW(LoadStudy(db, "no-such-study"), CommandError);
}

// A study keeps the protocol text it was created with (its SHA-256 is the study's): one created
// while files still wrote "angle" opens, and runs the same angle-only RMS it always did.
TEST(Station, AStudyStoredWithARetiredSpellingStillOpensWithItsMeaning) {
  test::Station station;
  storage::Database db = OpenStation(station.db, "test");
  storage::StudyRecord old;
  old.code = "demo-2025";
  old.title = "Demo, created before the spelling change";
  old.protocol_json = WithRetiredRmsSpelling();
  db.CreateStudy(old, storage::Actor{"test", "a study of an earlier release"});
  const StudyContext context = LoadStudy(db, "demo-2025");
  EXPECT_EQ(context.study.protocol_sha256, base::Sha256Hex(old.protocol_json));
  EXPECT_EQ(context.protocol.metrics.rms_variant, core::RmsVariant::kAngleOnly);
  EXPECT_EQ(context.protocol, LoadStudy(db, "demo").protocol);
}

}  // namespace
}  // namespace hsc::app
