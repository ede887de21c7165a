#pragma once

// Driving the station's window as an operator would, for its tests: fields filled by their
// object names, buttons clicked, events processed until the window shows what is awaited; the
// dialogs answered by the test (every question it was asked is kept).

#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QLabel>
#include <QLineEdit>
#include <QSpinBox>
#include <QTest>
#include <deque>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/app/station/station_window.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/tests/app/cli/station_fixture.hpp"

namespace hsc::app::station::test {

/// Answers the station's questions: yes to every confirmation (or `confirm_answer`), and the
/// queued texts in order.
struct Answers {
  std::vector<QString> questions;
  std::deque<QString> texts;
  bool confirm_answer = true;

  StationDialogs Dialogs() {
    StationDialogs d;
    d.confirm = [this](QWidget*, const QString&, const QString& question) {
      questions.push_back(question);
      return confirm_answer;
    };
    d.ask_text = [this](QWidget*, const QString&, const QString& label) -> std::optional<QString> {
      questions.push_back(label);
      if (texts.empty()) return std::nullopt;
      QString text = texts.front();
      texts.pop_front();
      return text;
    };
    return d;
  }
};

/// The opening the station's tests share: a temporary station database of the demo study (or
/// of `protocol`), the participants `enrolled` enrolled as `hsc enroll` enrols them, the test's
/// answers to the station's questions, and the station's window on that database (`options`
/// with the database's path), shown.
struct StationOnATempDatabase {
  explicit StationOnATempDatabase(const std::vector<std::string>& enrolled = {},
                                  StationOptions options = {"", "therapist", "", {}},
                                  const std::string& protocol = app::test::DemoProtocol())
      : station(2, protocol),
        window(WithDatabase(std::move(options), station.db, enrolled), answers.Dialogs()) {
    window.show();
  }

  app::test::Station station;
  Answers answers;
  StationWindow window;

 private:
  StationOptions WithDatabase(StationOptions options, const std::string& db,
                              const std::vector<std::string>& enrolled) {
    options.db_path = db;
    std::ostringstream out;
    for (const std::string& code : enrolled) RunEnroll(station.Candidate(code), out);
    return options;
  }
};

/// The sessions of participant `code` as stored, oldest first (none for an unknown code).
inline std::vector<storage::SessionRecord> SessionsOf(const std::string& db_path,
                                                      const std::string& code) {
  storage::Database db = OpenStation(db_path, "test");
  const auto p = db.FindParticipant(LoadStudy(db, "").study.id, code);
  if (!p) return {};
  return db.ListSessions(p->id);
}

/// The trials of a stored session, in the order they ran.
inline std::vector<storage::TrialRecord> TrialsOf(const std::string& db_path,
                                                  std::int64_t session_id) {
  storage::Database db = OpenStation(db_path, "test");
  return db.ListTrialsOfSession(session_id);
}

/// One line per trial: set, trial, attempt, status and reason (for a failure's message).
inline std::string Describe(const std::vector<storage::TrialRecord>& trials) {
  std::string text;
  for (const storage::TrialRecord& t : trials) {
    text += "\n  set " + std::to_string(t.set_number) + " trial " + std::to_string(t.trial_number) +
            " attempt " + std::to_string(t.attempt) + ": " + std::string(core::ToString(t.status)) +
            (t.status_reason.empty() ? "" : " (" + t.status_reason + ")");
  }
  return text;
}

/// The trials of a real-time session that completed, in order, once each attempt that did not
/// is checked to have been aborted by the device's watchdog. On a virtual machine the host can
/// stop a virtual CPU for about 100 ms (app/README.md, "Real time under load"); the watchdog then
/// holds the arm and the trial runs again as a new attempt, as it must. The tests that use this
/// are about who is at the handle, not about that machine: any other end fails them.
inline std::vector<storage::TrialRecord> CompletedAfterWatchdogRetries(
    const std::vector<storage::TrialRecord>& trials) {
  std::vector<storage::TrialRecord> complete;
  for (const storage::TrialRecord& t : trials) {
    if (t.status == core::TrialStatus::kComplete) {
      complete.push_back(t);
    } else {
      EXPECT_EQ(t.status, core::TrialStatus::kAborted) << Describe(trials);
      EXPECT_NE(t.status_reason.find("watchdog"), std::string::npos) << Describe(trials);
    }
  }
  return complete;
}

template <typename T>
T* Find(QWidget& window, const char* name) {
  T* widget = window.findChild<T*>(name);
  if (widget == nullptr) throw std::runtime_error(std::string("no widget named ") + name);
  return widget;
}

inline void Click(QWidget& window, const char* name) {
  QTest::mouseClick(Find<QAbstractButton>(window, name), Qt::LeftButton);
}

inline void Type(QWidget& window, const char* name, const QString& text) {
  QLineEdit* edit = Find<QLineEdit>(window, name);
  edit->clear();
  QTest::keyClicks(edit, text);
}

inline void Choose(QWidget& window, const char* name, const QString& data) {
  QComboBox* combo = Find<QComboBox>(window, name);
  const int index = combo->findData(data);
  combo->setCurrentIndex(index >= 0 ? index : combo->findText(data));
}

inline QString Text(QWidget& window, const char* name) {
  return Find<QLabel>(window, name)->text();
}

/// Processes events until `done` or `timeout_ms`; false on timeout. `done` is asked at least
/// every 20 ms of processing (QTest::qWaitFor processes for as long as events keep coming, and
/// a session's frames keep coming).
// Bounded for a sanitizer build on a loaded machine (whole lockstep sessions run meanwhile).
inline bool WaitFor(const std::function<bool()>& done, int timeout_ms = 240000) {
  QElapsedTimer waited;
  waited.start();
  while (!done()) {
    if (waited.elapsed() > timeout_ms) return false;
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    QCoreApplication::sendPostedEvents(nullptr, QEvent::DeferredDelete);
  }
  return true;
}

/// Station options whose lockstep sessions run at 20 times real time (RunnerOptions::
/// lockstep_speed): a 30-s trial takes 1.5 s, so a key pressed when the live view first shows
/// it reaches that trial, as it would at the console, instead of racing an unpaced simulation.
inline StationOptions FollowableLockstep(const std::string& station_name = "") {
  StationOptions options{"", "therapist", station_name, {}};
  options.device.lockstep_speed = 20.0;
  return options;
}

/// The session page's fields for a fast run: the simulated arm in this program, lockstep, a
/// synthetic participant.
inline void SimulatedLockstep(QWidget& window, const QString& model) {
  Choose(window, "session_device", "inprocess");
  Choose(window, "session_clock", "lockstep");
  Type(window, "session_participant_model", model);
}

/// Begins P01's session scripted on the simulated arm in this program, in `clock` ("lockstep"
/// or "realtime"), with a person at the handle (`arm`: "mouse", "gamepad", with parameters as
/// the option's). True when it runs; false with the form's error.
inline bool BeginWithAPersonAtTheHandle(StationWindow& window, const QString& arm,
                                        const QString& clock) {
  window.tabs().setCurrentWidget(&window.session_page());
  window.session_page().Select("P01", false);
  Choose(window, "session_device", "inprocess");
  Choose(window, "session_clock", clock);
  Find<QComboBox>(window, "session_arm")->setCurrentText(arm);
  Find<QCheckBox>(window, "session_unattended")->setChecked(true);
  Click(window, "session_start");
  return window.session_page().running();
}

/// Runs the session as an operator at the console does: Space when the live view waits for
/// them (a set-up step, the start, a set break), `during_trial` once when the first trial runs.
/// Returns false when it did not end in time.
inline bool OperateSession(StationWindow& window, const std::function<void()>& during_trial) {
  bool trial_seen = false;
  QString last_pressed;
  QElapsedTimer since_press;
  since_press.start();
  return WaitFor([&] {
    if (!window.session_page().running()) return true;
    const QString state = Text(window, "live_state");
    const QString setup = Text(window, "live_setup");
    const QString moment = state + "|" + setup + "|" + Text(window, "live_heading");
    const bool waiting = setup.contains("Space / S: done") || state == "READY" ||
                         state == "SET BREAK" || state == "PAUSED";
    // Once per thing awaited; again if it still waits half a second later (a key the state
    // machine refused while the robot was still re-homing).
    if (waiting && (moment != last_pressed || since_press.elapsed() > 500)) {
      window.session_page().PressKey(' ');
      last_pressed = moment;
      since_press.restart();
    }
    if (state == "TRIAL RUNNING" && !trial_seen) {
      trial_seen = true;
      if (during_trial) during_trial();
    }
    return false;
  });
}

}  // namespace hsc::app::station::test
