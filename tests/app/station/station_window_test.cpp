// The operator station driven as a person would, on the offscreen platform: a clinic day from
// the enrolments to the export, checked in the database afterwards.

#include "hsc/app/station/station_window.hpp"

#include <gtest/gtest.h>

#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTableWidget>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/app/station/participant_window.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/tests/app/cli/station_fixture.hpp"
#include "hsc/tests/app/station/station_driver.hpp"

namespace hsc::app::station {
namespace {

using app::test::Station;
using test::Answers;
using test::Click;
using test::Find;
using test::Text;
using test::Type;
using test::WaitFor;

int LineCount(const std::filesystem::path& file) {
  std::ifstream in(file);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines;
}

// The message `hsc enroll` gives for the same answers (nothing is written when it refuses).
std::string CliEnrolError(const EnrollOptions& options) {
  std::ostringstream out;
  try {
    RunEnroll(options, out);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

void EnrolOnTheForm(StationWindow& window, const QString& code, int age) {
  window.tabs().setCurrentIndex(1);
  Type(window, "enrol_code", code);
  Find<QSpinBox>(window, "enrol_age")->setValue(age);
  Type(window, "enrol_consent_version", "demo-consent-1.0");
  Click(window, "enrol_save");
}

TEST(StationWindow, AClinicDayEnrolsTwoRunsBothSessionsWithANoteAndExportsIt) {
  test::StationOnATempDatabase opened({}, test::FollowableLockstep("station-1"));
  Answers& answers = opened.answers;
  const Station& station = opened.station;
  StationWindow& window = opened.window;

  // Enrolment: a 60-year-old is refused with the command line's words; then two are enrolled
  // and their group shown only once saved.
  EXPECT_TRUE(Text(window, "enrol_result").isEmpty());
  EnrolOnTheForm(window, "P09", 60);
  EnrollOptions refused = station.Candidate("P09");
  refused.age = 60;
  EXPECT_EQ(Text(window, "enrol_error").toStdString(), CliEnrolError(refused));
  EXPECT_TRUE(Text(window, "enrol_result").isEmpty()) << "nothing allocated";
  for (const QString code : {"P01", "P02"}) {
    EnrolOnTheForm(window, code, 30);
    EXPECT_TRUE(Text(window, "enrol_error").isEmpty()) << Text(window, "enrol_error").toStdString();
    EXPECT_TRUE(Text(window, "enrol_result").contains("enrolled '" + code + "'"));
    EXPECT_TRUE(Text(window, "enrol_result").contains(": group ")) << "the demo is unblinded";
  }

  // Today: both due for session 1.
  auto* today = Find<QTableWidget>(window, "today_table");
  ASSERT_EQ(today->rowCount(), 2);
  EXPECT_EQ(today->item(0, 1)->text(), "P01");
  EXPECT_TRUE(today->item(0, 4)->text().startsWith("due today"));

  // P01 at the console's keys: every set-up step confirmed, start, a typed note in a trial.
  today->selectRow(0);
  Click(window, "today_run");
  EXPECT_EQ(window.tabs().currentWidget(), &window.session_page());
  test::SimulatedLockstep(window, "synthetic:skill=0.5,seed=3");
  Click(window, "session_start");
  ASSERT_TRUE(window.session_page().running()) << Text(window, "session_error").toStdString();
  answers.texts.push_back("participant reports a tired shoulder");
  ASSERT_TRUE(test::OperateSession(window, [&] { window.session_page().PressKey('n'); }));
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString();
  EXPECT_EQ(Text(window, "live_state"), "SESSION OVER");
  EXPECT_FALSE(window.session_page().participant_window().frame().isNull());

  // P02 scripted (start and continue without the keys).
  today->selectRow(0);
  EXPECT_EQ(today->item(0, 1)->text(), "P02") << "P01 is done";
  Click(window, "today_run");
  Find<QCheckBox>(window, "session_unattended")->setChecked(true);
  Click(window, "session_start");
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString();
  EXPECT_EQ(today->rowCount(), 0) << "the demo has one session";

  // End of day: the export and the report figures, with the progress at its end.
  const std::filesystem::path export_dir = station.dir / "export";
  Type(window, "export_dir", QString::fromStdString(export_dir.string()));
  Click(window, "export_start");
  ASSERT_TRUE(WaitFor([&] { return !window.exporting(); }));
  EXPECT_TRUE(Text(window, "export_error").isEmpty()) << Text(window, "export_error").toStdString();
  auto* progress = Find<QProgressBar>(window, "export_progress");
  EXPECT_EQ(progress->value(), progress->maximum());
  EXPECT_EQ(LineCount(export_dir / "trials.csv"), 1 + 18) << "a header and 2 x 9 trials";
  int figures = 0;
  for (const auto& f : std::filesystem::directory_iterator(export_dir / "report")) {
    figures += f.path().extension() == ".png" ? 1 : 0;
  }
  EXPECT_GT(figures, 0);

  // The database: both sessions complete with every trial, the note where it was typed, the
  // set-up confirmed by the operator for P01 and scripted for P02.
  storage::Database db = OpenStation(station.db, "test");
  const StudyContext study = LoadStudy(db, "");
  for (const char* code : {"P01", "P02"}) {
    const auto p = db.FindParticipant(study.study.id, code);
    ASSERT_TRUE(p);
    const auto sessions = db.ListSessions(p->id);
    ASSERT_EQ(sessions.size(), 1u) << code;
    EXPECT_EQ(sessions[0].status, storage::SessionStatus::kComplete);
    EXPECT_EQ(sessions[0].station, "station-1");
    EXPECT_EQ(sessions[0].operator_name, "therapist");
    int complete = 0;
    for (const auto& t : db.ListTrialsOfSession(sessions[0].id)) {
      complete += t.status == core::TrialStatus::kComplete ? 1 : 0;
    }
    EXPECT_EQ(complete, 9) << code;
    int setup_steps = 0;
    int scripted_steps = 0;
    int notes = 0;
    for (const storage::AuditEvent& e : db.ListEvents()) {
      if (e.session_id != sessions[0].id) continue;
      if (e.what.rfind("session setup: ", 0) == 0) {
        ++setup_steps;
        scripted_steps += e.who.find("scripted") != std::string::npos ? 1 : 0;
        EXPECT_EQ(e.who.rfind("operator:therapist", 0), 0u) << e.who;
      }
      if (e.what == "note") {
        ++notes;
        // Where it was typed: the first trial, at a time inside it.
        int set = 0, trial = 0, attempt = 0;
        double at_s = -1.0;
        ASSERT_EQ(std::sscanf(e.why.c_str(),
                              "participant reports a tired shoulder (at set %d, trial %d, "
                              "attempt %d, trial time %lf s)",
                              &set, &trial, &attempt, &at_s),
                  4)
            << e.why;
        EXPECT_EQ(set, 1) << e.why;
        EXPECT_EQ(trial, 1) << e.why;
        EXPECT_EQ(attempt, 1) << e.why;
        EXPECT_GE(at_s, 0.0) << e.why;
        EXPECT_LE(at_s, 30.0) << e.why;
      }
    }
    EXPECT_EQ(setup_steps, 4) << code;
    EXPECT_EQ(scripted_steps, std::string(code) == "P01" ? 0 : 4) << code;
    EXPECT_EQ(notes, std::string(code) == "P01" ? 1 : 0) << code;
  }
}

TEST(StationWindow, TheConsolesKeysWorkOnTheLiveViewAndQuitAsksFirst) {
  test::StationOnATempDatabase opened({"P01"}, test::FollowableLockstep());
  const Station& station = opened.station;
  Answers& answers = opened.answers;
  StationWindow& window = opened.window;
  window.activateWindow();
  window.tabs().setCurrentWidget(&window.session_page());
  window.session_page().Select("P01", false);
  test::SimulatedLockstep(window, "synthetic:skill=0.5,seed=3");
  Click(window, "session_start");
  QWidget* live = Find<QWidget>(window, "live_view");
  ASSERT_TRUE(WaitFor([&] { return live->hasFocus(); }, 5000)) << "the keys go to the live view";
  // Space for each set-up step and the start, P in the first trial, then Q (asked, yes).
  bool paused = false;
  QString last;
  ASSERT_TRUE(WaitFor(
      [&] {
        if (!window.session_page().running()) return true;
        const QString state = Text(window, "live_state");
        const QString moment = state + Text(window, "live_setup");
        if (state == "TRIAL RUNNING" && !paused) {
          QTest::keyClick(live, Qt::Key_P);
          paused = true;
        } else if (state == "PAUSED" && moment != last) {
          QTest::keyClick(live, Qt::Key_Q);
        } else if (!paused && moment != last && (state == "READY")) {
          QTest::keyClick(live, Qt::Key_Space);
        }
        last = moment;
        return false;
      },
      15000));
  ASSERT_TRUE(paused) << Text(window, "live_state").toStdString() << " | "
                      << Text(window, "live_setup").toStdString() << " | "
                      << Text(window, "live_message").toStdString();
  ASSERT_FALSE(answers.questions.empty());
  EXPECT_TRUE(answers.questions.back().contains("End the session now?"));
  EXPECT_TRUE(Text(window, "session_error").contains("ended early"))
      << Text(window, "session_error").toStdString();

  const auto sessions = test::SessionsOf(station.db, "P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].status, storage::SessionStatus::kIncomplete);
  const auto trials = test::TrialsOf(station.db, sessions[0].id);
  ASSERT_EQ(trials.size(), 1u) << "paused in the first trial";
  EXPECT_EQ(trials[0].status, core::TrialStatus::kAborted) << "a pause aborts the trial";
  storage::Database db = OpenStation(station.db, "test");
  int confirmed = 0;
  for (const storage::AuditEvent& e : db.ListEvents({.session_id = sessions[0].id})) {
    confirmed += e.what.rfind("session setup: ", 0) == 0 && e.who == "operator:therapist" ? 1 : 0;
  }
  EXPECT_EQ(confirmed, 4) << "each set-up step confirmed with Space";
}

TEST(StationWindow, AbortEmergencyStopAndResetFromTheLiveViewsButtonsAreTheConsolesKeys) {
  test::StationOnATempDatabase opened({"P01"}, test::FollowableLockstep());
  const Station& station = opened.station;
  Answers& answers = opened.answers;
  StationWindow& window = opened.window;
  window.tabs().setCurrentWidget(&window.session_page());
  window.session_page().Select("P01", false);
  test::SimulatedLockstep(window, "synthetic:skill=0.5,seed=3");
  Click(window, "session_start");
  // Space (its button) for each set-up step and each start; in the first attempt Abort, in the
  // second E-stop, then Reset, and once the device is back and the session ready, Quit (asked,
  // yes).
  int step = 0;  // 0: abort next, 1: e-stop next, 2: reset next, 3: quit next, 4: done
  QString last;
  ASSERT_TRUE(WaitFor(
      [&] {
        if (!window.session_page().running()) return true;
        const QString state = Text(window, "live_state");
        const QString moment = state + Text(window, "live_setup");
        if (state == "TRIAL RUNNING" && moment != last && step < 2) {
          Click(window, step == 0 ? "key_a" : "key_e");
          ++step;
        } else if (state.startsWith("FAULT") && step == 2) {
          Click(window, "key_r");
          ++step;
        } else if (state == "READY" && moment != last && step == 3) {
          Click(window, "key_q");
          ++step;
        } else if ((state == "READY" || state == "SET BREAK") && moment != last) {
          Click(window, "key_space");
        }
        last = moment;
        return false;
      },
      30000));
  ASSERT_EQ(step, 4) << Text(window, "live_state").toStdString() << " | "
                     << Text(window, "live_message").toStdString();

  const auto sessions = test::SessionsOf(station.db, "P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].status, storage::SessionStatus::kIncomplete);
  // Paced (FollowableLockstep), each key reaches the trial the live view showed: the abort the
  // first attempt, the e-stop the next trial the window saw running.
  const auto trials = test::TrialsOf(station.db, sessions[0].id);
  ASSERT_GE(trials.size(), 2u);
  EXPECT_EQ(trials[0].status, core::TrialStatus::kAborted);
  EXPECT_EQ(trials[0].status_reason, "aborted by the operator");
  EXPECT_EQ(trials[1].set_number, trials[0].set_number);
  EXPECT_EQ(trials[1].trial_number, trials[0].trial_number);
  EXPECT_EQ(trials[1].attempt, 2) << "the aborted trial ran again";
  EXPECT_EQ(trials.back().status, core::TrialStatus::kAborted);
  EXPECT_NE(trials.back().status_reason.find("e-stop"), std::string::npos)
      << trials.back().status_reason;
  for (std::size_t i = 1; i + 1 < trials.size(); ++i) {
    EXPECT_EQ(trials[i].status, core::TrialStatus::kComplete) << "trial " << i;
  }
  // The abort was asked first (it cannot be undone); so was quitting, once the session was
  // ready again after the reset.
  ASSERT_FALSE(answers.questions.empty());
  EXPECT_TRUE(answers.questions.front().contains("Abort the running trial?"))
      << answers.questions.front().toStdString();
  EXPECT_TRUE(answers.questions.back().contains("End the session now?"))
      << answers.questions.back().toStdString();
  // Audited as `hsc session run` audits it: the session's end, early, by the operator.
  storage::Database db = OpenStation(station.db, "test");
  int ended = 0;
  for (const storage::AuditEvent& e : db.ListEvents({.session_id = sessions[0].id})) {
    if (e.what != "session end") continue;
    ++ended;
    EXPECT_EQ(e.who, "operator:therapist");
    EXPECT_NE(e.why.find("ended early"), std::string::npos) << e.why;
  }
  EXPECT_EQ(ended, 1);
}

TEST(StationWindow, SetUpValuesOutOfRangeAreShownInTheCommandLinesWordsAndNothingRuns) {
  test::StationOnATempDatabase opened({"P01"});
  const Station& station = opened.station;
  StationWindow& window = opened.window;
  std::ostringstream out;
  window.session_page().Select("P01", false);
  test::SimulatedLockstep(window, "synthetic:skill=0.5,seed=3");
  Find<QDoubleSpinBox>(window, "session_arm_mass")->setValue(-1.0);
  SessionRunOptions cli = window.session_page().OptionsFromFields();
  cli.view = nullptr;
  cli.display = "none";
  std::string expected;
  try {
    RunSession(cli, out);
  } catch (const std::exception& e) {
    expected = e.what();
  }
  ASSERT_FALSE(expected.empty());
  Click(window, "session_start");
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  EXPECT_EQ(Text(window, "session_error").toStdString(), expected);
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  EXPECT_TRUE(db.ListSessions(p->id).empty());
}

TEST(StationWindow, ClosingTheWindowMidTrialAsksStopsTheSessionSafelyAndTodayResumesIt) {
  Station station;
  std::ostringstream out;
  RunEnroll(station.Candidate("P01"), out);
  Answers answers;
  // The first day's station is gone (and with it what it held of the database) before the next
  // day's opens it, as when the program was closed.
  auto first = std::make_unique<StationWindow>(StationOptions{station.db, "therapist", "", {}},
                                               answers.Dialogs());
  StationWindow& window = *first;
  window.show();
  window.session_page().Select("P01", false);
  // In real time, so that the window closes in the trial it waited for however loaded the
  // machine is (a lockstep trial can end before the question is answered); resumed in lockstep.
  test::SimulatedLockstep(window, "synthetic:skill=0.5,seed=3");
  test::Choose(window, "session_clock", "realtime");
  Find<QCheckBox>(window, "session_unattended")->setChecked(true);
  Click(window, "session_start");
  ASSERT_TRUE(WaitFor([&] { return Text(window, "live_state") == "TRIAL RUNNING"; }));

  // Asked, and "no" keeps it running.
  answers.confirm_answer = false;
  EXPECT_FALSE(window.close());
  EXPECT_TRUE(window.session_page().running());
  ASSERT_EQ(answers.questions.size(), 1u);
  EXPECT_TRUE(answers.questions[0].contains("A session is running"));
  answers.confirm_answer = true;
  EXPECT_TRUE(window.close());
  EXPECT_FALSE(window.session_page().running());

  std::size_t trials_before = 0;
  {
    storage::Database db = OpenStation(station.db, "test");
    const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
    const auto sessions = db.ListSessions(p->id);
    ASSERT_EQ(sessions.size(), 1u);
    EXPECT_EQ(sessions[0].status, storage::SessionStatus::kIncomplete) << "it stays due";
    const auto trials = db.ListTrialsOfSession(sessions[0].id);
    ASSERT_FALSE(trials.empty());
    EXPECT_LT(trials.size(), 9u);
    for (const auto& t : trials) EXPECT_NE(t.status, core::TrialStatus::kRunning);
    EXPECT_EQ(trials.back().status, core::TrialStatus::kAborted) << "the trial it stopped";
    trials_before = trials.size();
  }
  first.reset();

  // The next day's station: Today says it was interrupted, and it resumes from there.
  StationWindow next({station.db, "therapist", "", {}}, answers.Dialogs());
  auto* today = Find<QTableWidget>(next, "today_table");
  ASSERT_EQ(today->rowCount(), 1);
  EXPECT_TRUE(today->item(0, 4)->text().contains("interrupted earlier, it resumes"))
      << today->item(0, 4)->text().toStdString();
  today->selectRow(0);
  Click(next, "today_run");
  test::SimulatedLockstep(next, "synthetic:skill=0.5,seed=3");
  Find<QCheckBox>(next, "session_unattended")->setChecked(true);
  Click(next, "session_start");
  ASSERT_TRUE(WaitFor([&] { return !next.session_page().running(); }));
  EXPECT_TRUE(Text(next, "session_error").isEmpty()) << Text(next, "session_error").toStdString();
  storage::Database db = OpenStation(station.db, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, "P01");
  const auto sessions = db.ListSessions(p->id);
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[1].status, storage::SessionStatus::kComplete);
  int complete = 0;
  for (const auto& session : sessions) {
    for (const auto& t : db.ListTrialsOfSession(session.id)) {
      complete += t.status == core::TrialStatus::kComplete ? 1 : 0;
    }
  }
  EXPECT_EQ(complete, 9) << "each planned trial once complete, after " << trials_before;
}

// A key pressed as on the keyboard: to the widget that has the focus (shortcuts and mnemonics
// are found from there, as for a real key); what it does has been done on return.
void Press(QWidget& window, Qt::Key key, Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
  QWidget* focus = QApplication::focusWidget();
  QTest::keyClick(focus != nullptr ? focus : &window, key, modifiers);
  // A button's mnemonic clicks it as Space does: animated, its click a moment later.
  QTest::qWait(modifiers.testFlag(Qt::AltModifier) ? 250 : 0);
}

void TypeKeys(QWidget& window, const QString& text) {
  QWidget* focus = QApplication::focusWidget();
  QTest::keyClicks(focus != nullptr ? focus : &window, text);
}

// The named widget the focus is in (its own name, or its nearest named parent's).
QString FocusName() {
  for (QWidget* w = QApplication::focusWidget(); w != nullptr; w = w->parentWidget()) {
    if (!w->objectName().isEmpty() && !w->objectName().startsWith("qt_")) return w->objectName();
  }
  return {};
}

// The mnemonics (Alt+letter) of what can be seen on the window's current screen: the tabs',
// the buttons' and the labels' that lead to a field.
std::vector<std::pair<QKeySequence, QString>> VisibleMnemonics(StationWindow& window) {
  std::vector<std::pair<QKeySequence, QString>> found;
  for (int i = 0; i < window.tabs().count(); ++i) {
    found.emplace_back(QKeySequence::mnemonic(window.tabs().tabText(i)), window.tabs().tabText(i));
  }
  for (QAbstractButton* b : window.findChildren<QAbstractButton*>()) {
    if (b->isVisible()) found.emplace_back(QKeySequence::mnemonic(b->text()), b->text());
  }
  for (QLabel* l : window.findChildren<QLabel*>()) {
    if (l->isVisible() && l->buddy() != nullptr) {
      found.emplace_back(QKeySequence::mnemonic(l->text()), l->text());
    }
  }
  return found;
}

TEST(StationWindow, EveryActionIsReachableByKeyboardInASaneTabOrder) {
  test::StationOnATempDatabase opened;
  const Station& station = opened.station;
  StationWindow& window = opened.window;
  QApplication::setActiveWindow(&window);
  ASSERT_TRUE(QTest::qWaitForWindowActive(&window));

  // On each screen: every button has a mnemonic, and no two things seen share one.
  for (int page = 0; page < window.tabs().count(); ++page) {
    Press(window, static_cast<Qt::Key>(Qt::Key_1 + page), Qt::ControlModifier);
    ASSERT_EQ(window.tabs().currentIndex(), page) << "Ctrl+" << page + 1;
    std::map<QString, QString> seen;
    for (const auto& [mnemonic, text] : VisibleMnemonics(window)) {
      const bool console_key = text.contains('\n');  // the live view's keys: their own key
      if (mnemonic.isEmpty()) {
        EXPECT_TRUE(console_key || text.isEmpty() || !text.contains('&'))
            << "page " << page << ": '" << text.toStdString() << "'";
        continue;
      }
      const QString key = mnemonic.toString();
      EXPECT_EQ(seen.count(key), 0u)
          << "page " << page << ": " << key.toStdString() << " for '" << text.toStdString()
          << "' and '" << seen[key].toStdString() << "'";
      seen[key] = text;
    }
    for (QPushButton* b : window.findChildren<QPushButton*>()) {
      if (!b->isVisible() || b->text().contains('\n')) continue;
      EXPECT_FALSE(QKeySequence::mnemonic(b->text()).isEmpty())
          << "page " << page << ": '" << b->text().toStdString() << "' has no key";
    }
  }

  // Enrolment by keys alone: Alt+E, the code, the consent version, Alt+V saves.
  Press(window, Qt::Key_E, Qt::AltModifier);
  ASSERT_EQ(window.tabs().currentIndex(), 1);
  Press(window, Qt::Key_C, Qt::AltModifier);
  ASSERT_EQ(FocusName(), "enrol_code");
  TypeKeys(window, "P01");
  Press(window, Qt::Key_F, Qt::AltModifier);
  ASSERT_EQ(FocusName(), "enrol_consent_version");
  TypeKeys(window, "demo-consent-1.0");
  Press(window, Qt::Key_V, Qt::AltModifier);
  ASSERT_TRUE(WaitFor([&] { return !Text(window, "enrol_result").isEmpty(); }, 10000))
      << Text(window, "enrol_error").toStdString();
  EXPECT_TRUE(Text(window, "enrol_result").contains("enrolled 'P01'"));

  // Today: Alt+U to the table, Down to its row, Alt+R runs it on the Session screen.
  Press(window, Qt::Key_T, Qt::AltModifier);
  Press(window, Qt::Key_U, Qt::AltModifier);
  ASSERT_EQ(FocusName(), "today_table");
  Press(window, Qt::Key_Down);
  Press(window, Qt::Key_R, Qt::AltModifier);
  ASSERT_EQ(window.tabs().currentWidget(), &window.session_page())
      << Text(window, "today_error").toStdString() << " row "
      << Find<QTableWidget>(window, "today_table")->currentRow() << " focus "
      << FocusName().toStdString();

  // The Session form's tab order is its fields' order, top to bottom.
  Press(window, Qt::Key_C, Qt::AltModifier);
  ASSERT_EQ(FocusName(), "session_code");
  std::vector<QString> order;
  std::vector<int> heights;
  for (int i = 0; i < 40 && FocusName() != "session_start"; ++i) {
    if (order.empty() || order.back() != FocusName()) {
      order.push_back(FocusName());
      heights.push_back(QApplication::focusWidget()->mapTo(&window, QPoint(0, 0)).y());
    }
    Press(window, Qt::Key_Tab);
  }
  ASSERT_EQ(FocusName(), "session_start");
  const std::vector<QString> expected = {"session_code",         "session_device",
                                         "session_spawn_device", "session_domain",
                                         "session_profile",      "session_clock",
                                         "session_arm",          "session_participant_model",
                                         "session_arm_mass",     "session_inertia",
                                         "session_shoulder",     "session_limits",
                                         "session_force",        "session_force_reason",
                                         "session_unattended"};
  EXPECT_EQ(order, expected);
  EXPECT_TRUE(std::is_sorted(heights.begin(), heights.end()));

  // The simulated arm in lockstep and a synthetic participant chosen by keys, scripted, Alt+B
  // begins; the session runs to its end.
  Press(window, Qt::Key_V, Qt::AltModifier);
  ASSERT_EQ(FocusName(), "session_device");
  Press(window, Qt::Key_Down);
  Press(window, Qt::Key_K, Qt::AltModifier);
  Press(window, Qt::Key_Down);
  Press(window, Qt::Key_P, Qt::AltModifier);
  TypeKeys(window, "synthetic:skill=0.5,seed=3");
  Press(window, Qt::Key_W, Qt::AltModifier);
  EXPECT_TRUE(Find<QCheckBox>(window, "session_unattended")->isChecked());
  const SessionRunOptions chosen = window.session_page().OptionsFromFields();
  EXPECT_EQ(chosen.device, "inprocess");
  EXPECT_EQ(chosen.clock, "lockstep");
  Press(window, Qt::Key_B, Qt::AltModifier);
  ASSERT_TRUE(window.session_page().running()) << Text(window, "session_error").toStdString();
  ASSERT_TRUE(WaitFor([&] { return !window.session_page().running(); }));
  EXPECT_TRUE(Text(window, "session_error").isEmpty())
      << Text(window, "session_error").toStdString();

  // End of day: Alt+D, Alt+F to the folder, Alt+X exports.
  Press(window, Qt::Key_D, Qt::AltModifier);
  Press(window, Qt::Key_F, Qt::AltModifier);
  ASSERT_EQ(FocusName(), "export_dir");
  Press(window, Qt::Key_A, Qt::ControlModifier);
  const std::filesystem::path export_dir = station.dir / "export";
  TypeKeys(window, QString::fromStdString(export_dir.string()));
  // Alt+R: without the report figures (one unassisted session has no PRA to draw).
  Press(window, Qt::Key_R, Qt::AltModifier);
  EXPECT_FALSE(Find<QCheckBox>(window, "export_report")->isChecked());
  Press(window, Qt::Key_X, Qt::AltModifier);
  ASSERT_TRUE(WaitFor([&] { return !window.exporting(); }));
  EXPECT_TRUE(Text(window, "export_error").isEmpty()) << Text(window, "export_error").toStdString();
  EXPECT_EQ(LineCount(export_dir / "trials.csv"), 1 + 9) << "a header and the session's trials";
}

TEST(StationWindow, WithdrawOnTodayAsksForAReasonConfirmsAndIsAuditedAsFromTheCommandLine) {
  test::StationOnATempDatabase opened({"P01", "P02"});
  const Station& station = opened.station;
  Answers& answers = opened.answers;
  StationWindow& window = opened.window;
  window.tabs().setCurrentIndex(0);
  window.Refresh();
  auto* table = Find<QTableWidget>(window, "today_table");
  const auto select = [&](const QString& code) {
    for (int row = 0; row < table->rowCount(); ++row) {
      if (table->item(row, 1) != nullptr && table->item(row, 1)->text() == code) {
        table->selectRow(row);
        return true;
      }
    }
    return false;
  };
  const auto withdrawn = [&](const std::string& code) {
    storage::Database db = OpenStation(station.db, "test");
    return db.FindParticipant(LoadStudy(db, "").study.id, code)->withdrawn_at.has_value();
  };

  // Cancelled at the confirmation: nothing changes.
  ASSERT_TRUE(select("P02"));
  answers.texts.push_back("moved away");
  answers.confirm_answer = false;
  Click(window, "today_withdraw");
  ASSERT_GE(answers.questions.size(), 2u);
  EXPECT_EQ(answers.questions[answers.questions.size() - 2], "Reason for the withdrawal:");
  EXPECT_TRUE(answers.questions.back().contains("cannot be undone"))
      << answers.questions.back().toStdString();
  EXPECT_FALSE(withdrawn("P02")) << "not confirmed";

  // Confirmed: withdrawn with the reason, audited as the operator, as `hsc withdraw` does.
  ASSERT_TRUE(select("P02"));
  answers.texts.push_back("moved away");
  answers.confirm_answer = true;
  Click(window, "today_withdraw");
  EXPECT_TRUE(Text(window, "today_error").isEmpty()) << Text(window, "today_error").toStdString();
  EXPECT_TRUE(withdrawn("P02"));
  EXPECT_FALSE(withdrawn("P01")) << "only the selected participant";
  storage::Database db = OpenStation(station.db, "test");
  const auto p02 = db.FindParticipant(LoadStudy(db, "").study.id, "P02");
  EXPECT_EQ(p02->withdrawal_reason, "moved away");
  int audited = 0;
  for (const storage::AuditEvent& e : db.ListEvents()) {
    if (e.what == "withdrawal" && e.participant_id == p02->id) {
      ++audited;
      EXPECT_EQ(e.who, "operator:therapist");
    }
  }
  EXPECT_EQ(audited, 1);
}

// At a site (`hsc station --site DIR`) the station's site folder gives the DDS domain and the
// DDS Security profile and the robot PC runs the device: the form shows the folder and turns off
// the fields it replaces, as the command line's options exclude them.
TEST(StationWindow, AtASiteTheSiteFolderIsShownAndTheFieldsItReplacesAreOff) {
  SessionRunOptions device;
  device.site = "/etc/hsc/site/station";
  test::StationOnATempDatabase at_site({}, {"", "therapist", "", device});
  StationWindow& window = at_site.window;
  EXPECT_EQ(Text(window, "session_site"), "/etc/hsc/site/station");
  for (const char* replaced : {"session_spawn_device", "session_domain", "session_profile"}) {
    EXPECT_FALSE(Find<QWidget>(window, replaced)->isEnabled()) << replaced;
  }
  const SessionRunOptions run = window.session_page().OptionsFromFields();
  EXPECT_EQ(run.site, "/etc/hsc/site/station") << "every session runs with it";
  EXPECT_FALSE(run.spawn_device);
  // Without a site: no such line, and the fields are the operator's.
  test::StationOnATempDatabase plain;
  EXPECT_EQ(plain.window.findChild<QLabel*>("session_site"), nullptr);
  EXPECT_TRUE(Find<QWidget>(plain.window, "session_domain")->isEnabled());
}

TEST(StationWindow, TodayShowsTheCommandLinesErrorWhenTheDatabaseIsInUse) {
  test::StationOnATempDatabase opened;
  const Station& station = opened.station;
  StationWindow& window = opened.window;
  std::string expected;
  {
    storage::Database held = OpenStation(station.db, "another hsc");
    try {
      OpenStation(station.db, "hsc station");
    } catch (const std::exception& e) {
      expected = e.what();
    }
    window.Refresh();
    EXPECT_EQ(Text(window, "today_error").toStdString(), expected);
  }
  ASSERT_FALSE(expected.empty());
  window.Refresh();
  EXPECT_TRUE(Text(window, "today_error").isEmpty());
}

}  // namespace
}  // namespace hsc::app::station
