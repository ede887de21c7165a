// The station's screens on a real X server (run by CTest under xvfb-run): a picture of each
// screen of a clinic day, saved as PNGs (beside the test, and half-size for the README) and
// checked: drawn (not one flat colour), the size the window has, showing what that screen is for.

#include <gtest/gtest.h>

#include <QImage>
#include <QPixmap>
#include <QTableWidget>
#include <filesystem>
#include <set>
#include <sstream>

#include "hsc/app/cli/station_commands.hpp"
#include "hsc/app/station/participant_window.hpp"
#include "hsc/app/station/station_window.hpp"
#include "hsc/tests/app/cli/station_fixture.hpp"
#include "hsc/tests/app/station/station_driver.hpp"

namespace hsc::app::station {
namespace {

using app::test::Station;
using test::Click;
using test::Find;
using test::Text;
using test::Type;

const std::filesystem::path kOut = std::filesystem::path(HSC_TEST_OUTPUT_DIR) / "station-screens";

// Distinct colours in a 64 x 64 grid over the image.
int Colours(const QImage& image) {
  std::set<QRgb> colours;
  for (int gy = 0; gy < 64; ++gy) {
    for (int gx = 0; gx < 64; ++gx) {
      colours.insert(image.pixel(gx * (image.width() - 1) / 63, gy * (image.height() - 1) / 63));
    }
  }
  return static_cast<int>(colours.size());
}

// Saves the picture full size and half size; returns it.
QImage Save(QWidget& widget, const std::string& name) {
  const QImage image = widget.grab().toImage();
  std::filesystem::create_directories(kOut);
  image.save(QString::fromStdString((kOut / (name + ".png")).string()));
  image.scaledToWidth(image.width() / 2, Qt::SmoothTransformation)
      .save(QString::fromStdString((kOut / (name + "-small.png")).string()));
  return image;
}

void ExpectDrawn(const QImage& image, const QWidget& widget, const std::string& name) {
  EXPECT_EQ(image.size(), widget.size() * widget.devicePixelRatioF()) << name;
  EXPECT_GT(Colours(image), 8) << name << " is not one flat colour";
}

TEST(StationScreens, EachScreenOfAClinicDayIsDrawnShowingWhatItIsFor) {
  ASSERT_EQ(QGuiApplication::platformName(), "xcb") << "run under xvfb-run";
  // One trial a set (a short day's pictures), paced so that the picture of the first trial is
  // taken while it runs.
  const hsc::test::TempDir protocol_dir("hsc-station-screens");
  Station station(2, app::test::ShortDemoProtocol(protocol_dir.path(), 30.0));
  test::Answers answers;
  StationOptions options = test::FollowableLockstep("station-1");
  options.db_path = station.db;
  StationWindow window(options, answers.Dialogs());
  window.show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));

  // Enrolment, with the allocation shown once saved.
  window.tabs().setCurrentIndex(1);
  Type(window, "enrol_code", "P01");
  Type(window, "enrol_consent_version", "demo-consent-1.0");
  Click(window, "enrol_save");
  ASSERT_TRUE(Text(window, "enrol_result").contains("group"))
      << Text(window, "enrol_error").toStdString();
  QTest::qWait(100);
  const QImage enrolment = Save(window, "enrolment");
  ExpectDrawn(enrolment, window, "enrolment");
  Type(window, "enrol_code", "P02");
  Type(window, "enrol_consent_version", "demo-consent-1.0");
  Click(window, "enrol_save");

  // Today.
  window.tabs().setCurrentIndex(0);
  auto* today = Find<QTableWidget>(window, "today_table");
  ASSERT_EQ(today->rowCount(), 2);
  QTest::qWait(100);
  ExpectDrawn(Save(window, "today"), window, "today");
  EXPECT_TRUE(today->item(1, 1)->text() == "P02" && today->item(1, 4)->text().contains("due"));

  // Session: the live view and the participant's window during the first trial.
  today->selectRow(0);
  Click(window, "today_run");
  test::SimulatedLockstep(window, "synthetic:skill=0.5,seed=3");
  Click(window, "session_start");
  bool grabbed = false;
  ASSERT_TRUE(test::OperateSession(window, [&] {
    EXPECT_TRUE(Text(window, "live_heading").contains("P01, session 1, set 1 of 3"))
        << Text(window, "live_heading").toStdString();
    QTest::qWait(50);
    const QImage live = Save(window, "session");
    ExpectDrawn(live, window, "session");
    EXPECT_TRUE(Text(window, "live_acknowledged").startsWith("Device acknowledged: arm mass 2 kg"))
        << Text(window, "live_acknowledged").toStdString();
    QLabel* console = Find<QLabel>(window, "live_console_image");
    EXPECT_GT(Colours(console->grab().toImage()), 8) << "the console's picture is drawn";
    ParticipantWindow& participant = window.session_page().participant_window();
    const QImage seen = Save(participant, "participant");
    ExpectDrawn(seen, participant, "participant");
    grabbed = true;
  }));
  EXPECT_TRUE(grabbed);
  // P02 scripted, so that the report has both groups.
  today->selectRow(0);
  Click(window, "today_run");
  Find<QCheckBox>(window, "session_unattended")->setChecked(true);
  Click(window, "session_start");
  ASSERT_TRUE(test::WaitFor([&] { return !window.session_page().running(); }));

  // End of day after the export.
  window.tabs().setCurrentIndex(3);
  Type(window, "export_dir", QString::fromStdString((station.dir / "export").string()));
  Click(window, "export_start");
  ASSERT_TRUE(test::WaitFor([&] { return !window.exporting(); }));
  QTest::qWait(100);
  ExpectDrawn(Save(window, "end-of-day"), window, "end-of-day");
  EXPECT_TRUE(Text(window, "export_error").isEmpty()) << Text(window, "export_error").toStdString();
}

}  // namespace
}  // namespace hsc::app::station
