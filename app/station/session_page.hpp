#pragma once

// The station's "Session" screen: the set-up values in fields, then the live operator console
// (what the console window shows, in large type, with a button for each of the console's keys
// and the same keys) while `RunSession` runs on a thread of its own, and the participant's
// screen in a window of its own (participant_window.hpp). What the operator does reaches the
// session as the console's keys do (SessionView, app/cli/session_display.hpp).

#include <QImage>
#include <QWidget>
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hsc/app/cli/session_command.hpp"
#include "hsc/app/cli/session_display.hpp"
#include "hsc/app/station/station_dialogs.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QPushButton;
class QSpinBox;

namespace hsc::app::station {

class ParticipantWindow;

/// The station's SessionView: the display loop's frames, the newest kept for the window, and
/// the operator's intents and notes queued for the display loop. Thread-safe.
class StationView : public SessionView {
 public:
  /// `on_frame` is called on the display loop's thread after a new frame was kept (at most one
  /// pending call: it is called again only after TakeFrame).
  /// `pointer`: where the participant's mouse is over their frame (Pointer).
  StationView(std::function<void()> on_frame,
              std::function<std::optional<ui::PixelPoint>()> pointer = {})
      : on_frame_(std::move(on_frame)), pointer_(std::move(pointer)) {}

  void Show(const ui::ConsoleStatus& status, const ui::Image& participant,
            const ui::Image& console) override;
  std::vector<OperatorIntent> TakeIntents() override;
  std::vector<std::string> TakeNotes() override;
  void SetupAcknowledged(const SetupReport& report) override;
  std::optional<ui::PixelPoint> Pointer() override;

  struct Frame {
    ui::ConsoleStatus status;
    QImage participant;
    QImage console;
  };
  /// The newest frame, if one came since the last call.
  std::optional<Frame> TakeFrame();
  void Post(OperatorIntent intent);
  void PostNote(std::string text);
  /// The set-up the device acknowledged, in words (AcknowledgedSetupText), once it came.
  std::optional<std::string> TakeAcknowledged();

 private:
  std::function<void()> on_frame_;
  std::function<std::optional<ui::PixelPoint>()> pointer_;
  std::mutex mutex_;
  std::optional<Frame> frame_;
  bool frame_pending_ = false;
  std::vector<OperatorIntent> intents_;
  std::vector<std::string> notes_;
  std::optional<std::string> acknowledged_;
};

/// The set-up as the device acknowledged it, in the words of the walk-through's prompts
/// (SetupStepPrompt): "Device acknowledged: arm mass 2 kg, inertia 3 kg; shoulder (0, -0.3, 0)
/// m, limits -0.5 .. 0.5 m".
std::string AcknowledgedSetupText(const DeviceSetup& acknowledged);

struct SessionPageOptions {
  std::string db_path;
  std::string operator_name = "operator";
  std::string station;  ///< The station's name stored with each session; empty: the host name.
  /// The form's starting values for the device and who is at the handle (AddDeviceOptions),
  /// and what the form has no field for (--participant-profile, --site, the liveliness lease).
  SessionRunOptions defaults;
};

class SessionPage : public QWidget {
 public:
  SessionPage(SessionPageOptions options, StationDialogs dialogs, QWidget* parent = nullptr);
  ~SessionPage() override;

  /// Chooses the participant to run (from the Today screen); `resume` when their session was
  /// interrupted.
  void Select(const QString& code, bool resume);
  /// The run options from the fields (the set-up values as given; RunSession checks them).
  SessionRunOptions OptionsFromFields() const;
  /// Starts the session on its own thread; an error before it starts is shown in the window.
  void Start();
  /// From Start until the window has taken the session's end (Finished) or StopAndWait.
  bool running() const { return active_; }
  /// Asks the session to stop as a signal asks `hsc session run` (the trial is ended cleanly)
  /// and waits until it has.
  void StopAndWait();
  /// The console key `key` (ui::KeyLegend's code) as a button press: mapped in the runner's
  /// state as the console maps it, with a confirmation for what cannot be undone.
  void PressKey(int key);
  ParticipantWindow& participant_window() { return *participant_; }
  /// Called on the window's thread when a session has ended (its exit code, or its error).
  std::function<void(int exit_code, const QString& error)> on_finished;

 protected:
  void closeEvent(QCloseEvent* event) override;
  /// The console's keys while the live view has the focus, as PressKey.
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void BuildForm(QWidget* form);
  void BuildLive(QWidget* live);
  void ShowFrame();
  void AppendLog(const QString& line);
  void Finished(int exit_code, const QString& error);
  void SetRunning(bool running);

  SessionPageOptions options_;
  StationDialogs dialogs_;
  std::unique_ptr<ParticipantWindow> participant_;
  std::unique_ptr<StationView> view_;
  std::thread worker_;
  std::atomic<bool> finished_{false};
  bool active_ = false;
  std::atomic<bool> interrupted_{false};
  ui::RunnerState state_ = ui::RunnerState::kReady;
  bool resume_ = false;
  QString selected_code_;

  QComboBox* code_ = nullptr;
  QComboBox* device_ = nullptr;
  QComboBox* clock_ = nullptr;
  QCheckBox* spawn_device_ = nullptr;
  QSpinBox* domain_ = nullptr;
  QLineEdit* profile_ = nullptr;
  QComboBox* arm_ = nullptr;
  QLineEdit* participant_model_ = nullptr;
  QDoubleSpinBox* arm_mass_ = nullptr;
  QDoubleSpinBox* inertia_ = nullptr;
  QLineEdit* shoulder_ = nullptr;
  QLineEdit* limits_ = nullptr;
  QCheckBox* force_ = nullptr;
  QLineEdit* force_reason_ = nullptr;
  QCheckBox* unattended_ = nullptr;
  QPushButton* start_ = nullptr;
  QWidget* form_ = nullptr;
  QWidget* live_ = nullptr;
  QLabel* error_ = nullptr;
  QLabel* heading_ = nullptr;
  QLabel* state_label_ = nullptr;
  QLabel* trial_ = nullptr;
  QLabel* figures_ = nullptr;
  QLabel* device_mode_ = nullptr;
  QLabel* message_ = nullptr;
  QLabel* setup_ = nullptr;
  QLabel* acknowledged_ = nullptr;
  QLabel* console_image_ = nullptr;
  QComboBox* screen_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  std::vector<QPushButton*> key_buttons_;
};

/// The console's status in words, one line each, as the live view shows them.
QString StatusHeading(const ui::ConsoleStatus& status);
QString StatusTrial(const ui::ConsoleStatus& status);
QString StatusFigures(const ui::ConsoleStatus& status);

/// A ui::Image (BGR) as a QImage of its own.
QImage ToQImage(const ui::Image& image);

}  // namespace hsc::app::station
