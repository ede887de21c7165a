#include "hsc/app/station/station_window.hpp"

#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QShortcut>
#include <QSpinBox>
#include <QStatusBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QVBoxLayout>
#include <filesystem>
#include <sstream>

#include "hsc/app/cli/report_command.hpp"
#include "hsc/app/cli/station.hpp"
#include "hsc/app/cli/station_commands.hpp"
#include "hsc/app/station/line_stream.hpp"
#include "hsc/app/station/participant_window.hpp"
#include "hsc/base/utc_time.hpp"

namespace hsc::app::station {

StationDialogs QtDialogs() {
  StationDialogs dialogs;
  dialogs.confirm = [](QWidget* parent, const QString& title, const QString& question) {
    return QMessageBox::question(parent, title, question, QMessageBox::Yes | QMessageBox::No,
                                 QMessageBox::No) == QMessageBox::Yes;
  };
  dialogs.ask_text = [](QWidget* parent, const QString& title,
                        const QString& label) -> std::optional<QString> {
    bool ok = false;
    const QString text = QInputDialog::getText(parent, title, label, QLineEdit::Normal, "", &ok);
    if (!ok) return std::nullopt;
    return text;
  };
  return dialogs;
}

namespace {

QLabel* ErrorLabel(const char* object_name) {
  auto* label = new QLabel;
  label->setObjectName(object_name);
  label->setWordWrap(true);
  label->setStyleSheet("color: #b00020; font-weight: bold");
  return label;
}

QString WindowText(const protocols::DueWindow& window) {
  return QString::fromStdString(base::FormatDate(window.earliest) + " .. " +
                                (window.latest ? base::FormatDate(*window.latest) : "open"));
}

QString StatusText(const ScheduleEntry& entry) {
  QString text;
  switch (entry.status) {
    case DueStatus::kDue:
      text = "due today (inside its window)";
      break;
    case DueStatus::kOverdue:
      text = "MISSED: its window closed on " +
             QString::fromStdString(base::FormatDate(*entry.window.latest)) +
             " (runs only outside its window, with a reason)";
      break;
    case DueStatus::kNotYet:
      text = "not yet: its window opens on " +
             QString::fromStdString(base::FormatDate(entry.window.earliest));
      break;
  }
  if (entry.interrupted) text += "; interrupted earlier, it resumes";
  return text;
}

QString HandText(protocols::HandRequirement hand) {
  switch (hand) {
    case protocols::HandRequirement::kAny:
      return "either dominant hand";
    case protocols::HandRequirement::kLeft:
      return "left-handed";
    case protocols::HandRequirement::kRight:
      return "right-handed";
  }
  return "";
}

}  // namespace

StationWindow::StationWindow(StationOptions options, StationDialogs dialogs)
    : options_(std::move(options)), dialogs_(std::move(dialogs)) {
  setWindowTitle("HSC Trainer station - " + QString::fromStdString(options_.db_path));
  setObjectName("station_window");
  tabs_ = new QTabWidget;
  tabs_->setObjectName("station_tabs");
  tabs_->addTab(BuildToday(), "&Today");
  tabs_->addTab(BuildEnrolment(), "&Enrolment");
  SessionPageOptions session_options{options_.db_path, options_.operator_name, options_.station,
                                     options_.device};
  session_ = new SessionPage(session_options, dialogs_);
  tabs_->addTab(session_, "&Session");
  tabs_->addTab(BuildEndOfDay(), "End of &day");
  setCentralWidget(tabs_);
  session_->on_finished = [this](int exit_code, const QString& error) {
    statusBar()->showMessage(error.isEmpty()
                                 ? QString("session ended (exit status %1)").arg(exit_code)
                                 : "session not run: " + error);
    RefreshToday();
  };
  auto* refresh = new QShortcut(QKeySequence(Qt::Key_F5), this);
  connect(refresh, &QShortcut::activated, this, [this] { Refresh(); });
  // Each screen by keyboard: its tab's mnemonic (Alt+T, E, S, D), Ctrl+Tab, or Ctrl+1..4.
  for (int page = 0; page < tabs_->count(); ++page) {
    auto* go = new QShortcut(QKeySequence(Qt::CTRL | (Qt::Key_1 + page)), this);
    connect(go, &QShortcut::activated, this, [this, page] { tabs_->setCurrentIndex(page); });
  }
  resize(1360, 760);
  Refresh();
}

StationWindow::~StationWindow() {
  if (export_worker_.joinable()) export_worker_.join();
}

void StationWindow::Refresh() {
  RefreshToday();
  RefreshEnrolment();
}

QWidget* StationWindow::BuildToday() {
  auto* page = new QWidget;
  auto* layout = new QVBoxLayout(page);
  today_date_ = new QLabel;
  QFont big = today_date_->font();
  big.setPointSize(16);
  big.setBold(true);
  today_date_->setFont(big);
  layout->addWidget(today_date_);
  today_table_ = new QTableWidget(0, 5);
  today_table_->setObjectName("today_table");
  today_table_->setHorizontalHeaderLabels({"Study", "Participant", "Session", "Window", "Status"});
  today_table_->horizontalHeader()->setStretchLastSection(true);
  today_table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  today_table_->setSelectionMode(QAbstractItemView::SingleSelection);
  today_table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  QFont table_font = today_table_->font();
  table_font.setPointSize(13);
  today_table_->setFont(table_font);
  layout->addWidget(today_table_, 1);
  // Alt+U: the table, where the arrow keys choose the row.
  today_date_->setBuddy(today_table_);
  today_message_ = new QLabel;
  today_message_->setObjectName("today_message");
  layout->addWidget(today_message_);
  today_error_ = ErrorLabel("today_error");
  layout->addWidget(today_error_);
  auto* buttons = new QHBoxLayout;
  auto* run = new QPushButton("&Run the selected session");
  run->setObjectName("today_run");
  connect(run, &QPushButton::clicked, this, [this] { RunSelected(); });
  auto* note = new QPushButton("Add a &note...");
  note->setObjectName("today_note");
  connect(note, &QPushButton::clicked, this, [this] { NoteOnSelected(); });
  auto* withdraw = new QPushButton("&Withdraw...");
  withdraw->setObjectName("today_withdraw");
  connect(withdraw, &QPushButton::clicked, this, [this] { WithdrawSelected(); });
  auto* refresh = new QPushButton("Re&fresh (F5)");
  refresh->setObjectName("today_refresh");
  connect(refresh, &QPushButton::clicked, this, [this] { Refresh(); });
  for (QPushButton* b : {run, note, withdraw, refresh}) buttons->addWidget(b);
  buttons->addStretch(1);
  layout->addLayout(buttons);
  return page;
}

void StationWindow::RefreshToday() {
  today_error_->clear();
  const base::Date today = Today();
  today_date_->setText("Sessions d&ue on " + QString::fromStdString(base::FormatDate(today)));
  today_table_->setRowCount(0);
  try {
    storage::Database db = OpenStation(options_.db_path, "hsc station");
    const std::vector<ScheduleEntry> entries = ListSchedule(db, today);
    int due = 0;
    for (const ScheduleEntry& entry : entries) {
      const int row = today_table_->rowCount();
      today_table_->insertRow(row);
      const QStringList cells = {
          QString::fromStdString(entry.study_code), QString::fromStdString(entry.participant_code),
          QString("%1 of %2").arg(entry.session_number).arg(entry.session_count),
          WindowText(entry.window), StatusText(entry)};
      for (int column = 0; column < cells.size(); ++column) {
        auto* item = new QTableWidgetItem(cells[column]);
        if (column == 1) item->setData(Qt::UserRole, entry.interrupted);
        if (entry.status == DueStatus::kOverdue) item->setForeground(QColor("#b00020"));
        today_table_->setItem(row, column, item);
      }
      due += entry.status == DueStatus::kDue ? 1 : 0;
    }
    today_table_->resizeColumnsToContents();
    today_message_->setText(entries.empty()
                                ? "Nobody has a session to come (enrol a participant first)."
                                : QString("%1 due today, %2 listed.").arg(due).arg(entries.size()));
    if (today_table_->rowCount() > 0 && today_table_->currentRow() < 0) {
      today_table_->selectRow(0);
    }
  } catch (const std::exception& e) {
    today_error_->setText(QString::fromStdString(e.what()));
  }
}

QString StationWindow::SelectedCode() const {
  const int row = today_table_->currentRow();
  if (row < 0 || today_table_->item(row, 1) == nullptr) return {};
  return today_table_->item(row, 1)->text();
}

void StationWindow::RunSelected() {
  const QString code = SelectedCode();
  if (code.isEmpty()) {
    today_error_->setText("Select a participant in the list first.");
    return;
  }
  const bool interrupted =
      today_table_->item(today_table_->currentRow(), 1)->data(Qt::UserRole).toBool();
  session_->Select(code, interrupted);
  tabs_->setCurrentWidget(session_);
}

void StationWindow::NoteOnSelected() {
  today_error_->clear();
  const QString code = SelectedCode();
  if (code.isEmpty()) {
    today_error_->setText("Select a participant in the list first.");
    return;
  }
  const std::optional<QString> text =
      dialogs_.ask_text(this, "Add a note", "Note for " + code + " (kept in the audit log):");
  if (!text) return;
  try {
    std::ostringstream out;
    RunNote(options_.db_path, "", code.toStdString(), text->trimmed().toStdString(),
            options_.operator_name, out);
    today_message_->setText(QString::fromStdString(out.str()).trimmed());
  } catch (const std::exception& e) {
    today_error_->setText(QString::fromStdString(e.what()));
  }
}

void StationWindow::WithdrawSelected() {
  today_error_->clear();
  const QString code = SelectedCode();
  if (code.isEmpty()) {
    today_error_->setText("Select a participant in the list first.");
    return;
  }
  const std::optional<QString> reason =
      dialogs_.ask_text(this, "Withdraw " + code, "Reason for the withdrawal:");
  if (!reason) return;
  if (!dialogs_.confirm(this, "Withdraw " + code,
                        "Withdraw " + code +
                            " from the study? No further sessions run; this cannot be undone "
                            "(the data kept so far stays).")) {
    return;
  }
  try {
    std::ostringstream out;
    RunWithdraw(options_.db_path, "", code.toStdString(), reason->trimmed().toStdString(),
                options_.operator_name, out);
    RefreshToday();
    today_message_->setText(QString::fromStdString(out.str()).trimmed());
  } catch (const std::exception& e) {
    today_error_->setText(QString::fromStdString(e.what()));
  }
}

QWidget* StationWindow::BuildEnrolment() {
  auto* page = new QWidget;
  auto* outer = new QVBoxLayout(page);
  auto* box = new QGroupBox("Enrol a participant");
  auto* form = new QFormLayout(box);
  study_ = new QComboBox;
  study_->setObjectName("enrol_study");
  form->addRow("Stud&y:", study_);
  connect(study_, QOverload<int>::of(&QComboBox::activated), this, [this] { RefreshEnrolment(); });
  criteria_ = new QLabel;
  criteria_->setObjectName("enrol_criteria");
  criteria_->setWordWrap(true);
  form->addRow("Eligibility:", criteria_);
  code_ = new QLineEdit;
  code_->setObjectName("enrol_code");
  code_->setPlaceholderText("pseudonymous code, e.g. P01");
  form->addRow("&Code:", code_);
  sex_ = new QComboBox;
  sex_->setObjectName("enrol_sex");
  sex_->addItems({"F", "M", "X"});
  form->addRow("Se&x:", sex_);
  age_ = new QSpinBox;
  age_->setObjectName("enrol_age");
  age_->setRange(0, 120);
  age_->setValue(30);
  age_->setSuffix(" years");
  form->addRow("&Age:", age_);
  handedness_ = new QComboBox;
  handedness_->setObjectName("enrol_handedness");
  handedness_->addItems({"right", "left"});
  form->addRow("Dominant &hand:", handedness_);
  upper_limb_ = new QCheckBox("&Upper-limb impairment");
  upper_limb_->setObjectName("enrol_upper_limb");
  form->addRow(upper_limb_);
  cognitive_ = new QCheckBox("Co&gnitive impairment");
  cognitive_->setObjectName("enrol_cognitive");
  form->addRow(cognitive_);
  consent_version_ = new QLineEdit;
  consent_version_->setObjectName("enrol_consent_version");
  form->addRow("Consent &form version (as signed):", consent_version_);
  consent_date_ = new QLineEdit;
  consent_date_->setObjectName("enrol_consent_date");
  consent_date_->setPlaceholderText("YYYY-MM-DD; empty: today");
  form->addRow("Date of co&nsent:", consent_date_);
  strata_form_ = form;
  outer->addWidget(box);
  auto* save = new QPushButton("Sa&ve the enrolment");
  save->setObjectName("enrol_save");
  connect(save, &QPushButton::clicked, this, [this] { Enrol(); });
  outer->addWidget(save, 0, Qt::AlignLeft);
  enrol_result_ = new QLabel;
  enrol_result_->setObjectName("enrol_result");
  enrol_result_->setWordWrap(true);
  QFont big = enrol_result_->font();
  big.setPointSize(15);
  big.setBold(true);
  enrol_result_->setFont(big);
  outer->addWidget(enrol_result_);
  enrol_error_ = ErrorLabel("enrol_error");
  outer->addWidget(enrol_error_);
  outer->addStretch(1);
  return page;
}

void StationWindow::RefreshEnrolment() {
  enrol_error_->clear();
  try {
    storage::Database db = OpenStation(options_.db_path, "hsc station");
    const QString chosen = study_->currentText();
    study_->clear();
    for (const storage::StudyRecord& s : db.ListStudies()) {
      study_->addItem(QString::fromStdString(s.code));
    }
    if (!chosen.isEmpty() && study_->findText(chosen) >= 0) study_->setCurrentText(chosen);
    if (study_->count() == 0) {
      criteria_->setText("The station database has no study yet (run `hsc study create`).");
      return;
    }
    const StudyContext context = LoadStudy(db, study_->currentText().toStdString());
    const protocols::EligibilityCriteria& e = context.protocol.eligibility;
    criteria_->setText(QString("age %1 to %2 years, %3%4%5; consent on form %6")
                           .arg(e.age_min_years)
                           .arg(e.age_max_years)
                           .arg(HandText(e.dominant_hand))
                           .arg(e.exclude_upper_limb_impairment ? ", no upper-limb impairment" : "")
                           .arg(e.exclude_cognitive_impairment ? ", no cognitive impairment" : "")
                           .arg(QString::fromStdString(context.protocol.consent_form_version)));
    consent_version_->setPlaceholderText(
        QString::fromStdString(context.protocol.consent_form_version));
    for (auto& [factor, combo] : strata_) strata_form_->removeRow(combo);
    strata_.clear();
    for (const protocols::StratificationFactor& factor : context.protocol.stratification) {
      auto* combo = new QComboBox;
      combo->setObjectName(QString::fromStdString("enrol_stratum_" + factor.id));
      for (const std::string& level : factor.levels) combo->addItem(QString::fromStdString(level));
      strata_form_->addRow(QString::fromStdString(factor.id) + ":", combo);
      strata_.emplace_back(factor.id, combo);
    }
  } catch (const std::exception& e) {
    enrol_error_->setText(QString::fromStdString(e.what()));
  }
}

void StationWindow::Enrol() {
  enrol_error_->clear();
  enrol_result_->clear();
  EnrollOptions o;
  o.db_path = options_.db_path;
  o.study = study_->currentText().toStdString();
  o.code = code_->text().trimmed().toStdString();
  o.sex = sex_->currentText().toStdString();
  o.age = age_->value();
  o.handedness = handedness_->currentText().toStdString();
  o.consent_version = consent_version_->text().trimmed().toStdString();
  o.consent_date = consent_date_->text().trimmed().toStdString();
  o.upper_limb_impairment = upper_limb_->isChecked();
  o.cognitive_impairment = cognitive_->isChecked();
  for (const auto& [factor, combo] : strata_) o.strata[factor] = combo->currentText().toStdString();
  o.operator_name = options_.operator_name;
  if (o.code.empty()) {
    enrol_error_->setText("Enter the participant's pseudonymous code.");
    return;
  }
  try {
    std::ostringstream out;
    RunEnroll(o, out);
    enrol_result_->setText(QString::fromStdString(out.str()).trimmed());
    code_->clear();
    RefreshToday();
  } catch (const std::exception& e) {
    enrol_error_->setText(QString::fromStdString(e.what()));
  }
}

QWidget* StationWindow::BuildEndOfDay() {
  auto* page = new QWidget;
  auto* layout = new QVBoxLayout(page);
  auto* form = new QFormLayout;
  auto* folder = new QHBoxLayout;
  export_dir_ = new QLineEdit(
      QDir::current().filePath(QString::fromStdString("export-" + base::FormatDate(Today()))));
  export_dir_->setObjectName("export_dir");
  auto* browse = new QPushButton("&Browse...");
  connect(browse, &QPushButton::clicked, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Export to", export_dir_->text());
    if (!dir.isEmpty()) export_dir_->setText(dir);
  });
  folder->addWidget(export_dir_, 1);
  folder->addWidget(browse);
  auto* folder_label = new QLabel("Export &folder:");
  folder_label->setBuddy(export_dir_);
  form->addRow(folder_label, folder);
  export_report_ = new QCheckBox("With the &report figures (in report/ beside the export)");
  export_report_->setObjectName("export_report");
  export_report_->setChecked(true);
  form->addRow(export_report_);
  layout->addLayout(form);
  export_button_ = new QPushButton("E&xport the day");
  export_button_->setObjectName("export_start");
  connect(export_button_, &QPushButton::clicked, this, [this] { Export(); });
  layout->addWidget(export_button_, 0, Qt::AlignLeft);
  export_progress_ = new QProgressBar;
  export_progress_->setObjectName("export_progress");
  export_progress_->setFormat("%v of %m steps");
  export_progress_->setRange(0, 2);
  export_progress_->setValue(0);
  layout->addWidget(export_progress_);
  export_log_ = new QPlainTextEdit;
  export_log_->setObjectName("export_log");
  export_log_->setReadOnly(true);
  layout->addWidget(export_log_, 1);
  export_error_ = ErrorLabel("export_error");
  layout->addWidget(export_error_);
  return page;
}

void StationWindow::Export() {
  if (exporting()) return;
  if (export_worker_.joinable()) export_worker_.join();
  if (session_->running()) {
    export_error_->setText("A session is running: export when it has ended.");
    return;
  }
  export_error_->clear();
  export_log_->clear();
  const std::string dir = export_dir_->text().trimmed().toStdString();
  if (dir.empty()) {
    export_error_->setText("Choose the folder to export to.");
    return;
  }
  const bool report = export_report_->isChecked();
  export_progress_->setRange(0, report ? 2 : 1);
  export_progress_->setValue(0);
  export_button_->setEnabled(false);
  export_active_ = true;
  const std::string db_path = options_.db_path;
  const std::string operator_name = options_.operator_name;
  export_worker_ = std::thread([this, dir, report, db_path, operator_name] {
    int step = 0;
    LineStream out([this, &step](const std::string& line) {
      const QString text = QString::fromStdString(line);
      const int at = step;
      QMetaObject::invokeMethod(
          this, [this, at, text] { ExportStep(at, text); }, Qt::QueuedConnection);
    });
    QString error;
    try {
      RunExport(db_path, "", dir, false, operator_name, out);
      step = 1;
      out << "the export is complete\n";
      if (report) {
        RunReport(db_path, "", "", std::filesystem::path(dir) / "report", out);
        step = 2;
        out << "the report figures are in " << (std::filesystem::path(dir) / "report").string()
            << "\n";
      }
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    out.flush();
    QMetaObject::invokeMethod(
        this, [this, error] { ExportFinished(error); }, Qt::QueuedConnection);
  });
}

void StationWindow::ExportStep(int step, const QString& line) {
  export_log_->appendPlainText(line);
  export_progress_->setValue(step);
}

void StationWindow::ExportFinished(const QString& error) {
  if (export_worker_.joinable()) export_worker_.join();
  export_active_ = false;
  export_button_->setEnabled(true);
  if (!error.isEmpty()) export_error_->setText(error);
  statusBar()->showMessage(error.isEmpty() ? "export complete" : "export failed: " + error);
}

void StationWindow::closeEvent(QCloseEvent* event) {
  if (session_->running()) {
    if (!dialogs_.confirm(this, "A session is running",
                          "A session is running. Stop it safely (the trial is ended and "
                          "stored as aborted; the session stays due) and close the station?")) {
      event->ignore();
      return;
    }
    session_->StopAndWait();
  }
  if (export_worker_.joinable()) export_worker_.join();
  session_->participant_window().close();
  event->accept();
}

}  // namespace hsc::app::station
