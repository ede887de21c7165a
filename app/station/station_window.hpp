#pragma once

// `hsc station`: the clinic's day in one window (ARCHITECTURE §8, app/README.md "hsc station").
// Today (who is due, for which session, in or outside the window, what was missed), Enrolment
// (the protocol's eligibility questions and consent form; the allocation shown once saved),
// Session (session_page.hpp) and End of day (the export and the report figures). Every action
// calls the function the matching `hsc` sub-command runs (app/cli/station_commands.hpp,
// session_command.hpp, report_command.hpp), which opens the station database for the action
// and closes it again, so the station and the command line can take turns on one database.

#include <QMainWindow>
#include <atomic>
#include <string>
#include <thread>

#include "hsc/app/station/session_page.hpp"
#include "hsc/app/station/station_dialogs.hpp"

class QCheckBox;
class QComboBox;
class QFormLayout;
class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTabWidget;
class QTableWidget;

namespace hsc::app::station {

struct StationOptions {
  std::string db_path;
  std::string operator_name = "operator";
  std::string station;  ///< Stored with each session; empty: the host name.
  /// The device options `hsc station` was started with (AddDeviceOptions: those of `hsc
  /// session run`), the Session form's starting values.
  SessionRunOptions device;
};

class StationWindow : public QMainWindow {
 public:
  explicit StationWindow(StationOptions options, StationDialogs dialogs = QtDialogs());
  ~StationWindow() override;

  /// Reads the schedule again (Today) and the study's protocol (Enrolment).
  void Refresh();
  SessionPage& session_page() { return *session_; }
  QTabWidget& tabs() { return *tabs_; }
  /// From the export's start until the window has taken its end.
  bool exporting() const { return export_active_; }

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  QWidget* BuildToday();
  QWidget* BuildEnrolment();
  QWidget* BuildEndOfDay();
  void RefreshToday();
  void RefreshEnrolment();
  void Enrol();
  void RunSelected();
  void NoteOnSelected();
  void WithdrawSelected();
  void Export();
  void ExportStep(int step, const QString& line);
  void ExportFinished(const QString& error);
  QString SelectedCode() const;

  StationOptions options_;
  StationDialogs dialogs_;
  QTabWidget* tabs_ = nullptr;
  SessionPage* session_ = nullptr;

  QLabel* today_date_ = nullptr;
  QTableWidget* today_table_ = nullptr;
  QLabel* today_message_ = nullptr;
  QLabel* today_error_ = nullptr;

  QComboBox* study_ = nullptr;
  QLabel* criteria_ = nullptr;
  QLineEdit* code_ = nullptr;
  QComboBox* sex_ = nullptr;
  QSpinBox* age_ = nullptr;
  QComboBox* handedness_ = nullptr;
  QCheckBox* upper_limb_ = nullptr;
  QCheckBox* cognitive_ = nullptr;
  QLineEdit* consent_version_ = nullptr;
  QLineEdit* consent_date_ = nullptr;
  QFormLayout* strata_form_ = nullptr;
  std::vector<std::pair<std::string, QComboBox*>> strata_;
  QLabel* enrol_result_ = nullptr;
  QLabel* enrol_error_ = nullptr;

  QLineEdit* export_dir_ = nullptr;
  QCheckBox* export_report_ = nullptr;
  QPushButton* export_button_ = nullptr;
  QProgressBar* export_progress_ = nullptr;
  QPlainTextEdit* export_log_ = nullptr;
  QLabel* export_error_ = nullptr;
  std::thread export_worker_;
  bool export_active_ = false;
};

}  // namespace hsc::app::station
