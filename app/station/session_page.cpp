#include "hsc/app/station/session_page.hpp"

#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QGuiApplication>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScreen>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "hsc/app/cli/station.hpp"
#include "hsc/app/station/line_stream.hpp"
#include "hsc/app/station/participant_window.hpp"
#include "hsc/ui/operator_keys.hpp"

namespace hsc::app::station {

QImage ToQImage(const ui::Image& image) {
  if (image.empty()) return {};
  return QImage(image.data(), image.width(), image.height(),
                static_cast<qsizetype>(image.stride_bytes()), QImage::Format_BGR888)
      .copy();
}

void StationView::Show(const ui::ConsoleStatus& status, const ui::Image& participant,
                       const ui::Image& console) {
  Frame frame{status, ToQImage(participant), ToQImage(console)};
  bool notify = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    frame_ = std::move(frame);
    notify = !frame_pending_;
    frame_pending_ = true;
  }
  if (notify && on_frame_) on_frame_();
}

std::vector<OperatorIntent> StationView::TakeIntents() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(intents_, {});
}

std::vector<std::string> StationView::TakeNotes() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(notes_, {});
}

std::optional<StationView::Frame> StationView::TakeFrame() {
  const std::lock_guard<std::mutex> lock(mutex_);
  frame_pending_ = false;
  return std::exchange(frame_, std::nullopt);
}

void StationView::Post(OperatorIntent intent) {
  const std::lock_guard<std::mutex> lock(mutex_);
  intents_.push_back(intent);
}

void StationView::PostNote(std::string text) {
  const std::lock_guard<std::mutex> lock(mutex_);
  notes_.push_back(std::move(text));
}

void StationView::SetupAcknowledged(const SetupReport& report) {
  std::string text = AcknowledgedSetupText(report.acknowledged);
  const std::lock_guard<std::mutex> lock(mutex_);
  acknowledged_ = std::move(text);
}

std::optional<ui::PixelPoint> StationView::Pointer() {
  return pointer_ ? pointer_() : std::nullopt;
}

std::optional<std::string> StationView::TakeAcknowledged() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(acknowledged_, std::nullopt);
}

std::string AcknowledgedSetupText(const DeviceSetup& acknowledged) {
  return "Device acknowledged: " + SetupStepPrompt(SetupStep::kArmModel, acknowledged) + "; " +
         SetupStepPrompt(SetupStep::kWorkspace, acknowledged);
}

namespace {

const char* StateName(ui::RunnerState state) {
  switch (state) {
    case ui::RunnerState::kReady:
      return "READY";
    case ui::RunnerState::kCountdown:
      return "COUNTDOWN";
    case ui::RunnerState::kTrial:
      return "TRIAL RUNNING";
    case ui::RunnerState::kRest:
      return "REST (re-homing)";
    case ui::RunnerState::kSetBreak:
      return "SET BREAK";
    case ui::RunnerState::kPaused:
      return "PAUSED";
    case ui::RunnerState::kFaulted:
      return "FAULT: reset (R) or quit (Q)";
    case ui::RunnerState::kDone:
    case ui::RunnerState::kQuit:
      return "SESSION OVER";
  }
  return "";
}

QLabel* LargeLabel(int point_size, const char* object_name, bool bold = false) {
  auto* label = new QLabel;
  QFont font = label->font();
  font.setPointSize(point_size);
  font.setBold(bold);
  label->setFont(font);
  label->setObjectName(object_name);
  label->setWordWrap(true);
  return label;
}

// The console key of a button: its binding's code (ui::KeyLegend).
constexpr int kEscape = 27;

// Qt's key as the console's key code (a waitKey code: a lower-case letter, space, Esc), for
// the keys of the console's legend only; -1 for any other.
int ConsoleKey(int qt_key) {
  int key = -1;
  if (qt_key == Qt::Key_Space) key = ' ';
  if (qt_key == Qt::Key_Escape) key = kEscape;
  if (qt_key >= Qt::Key_A && qt_key <= Qt::Key_Z) key = 'a' + (qt_key - Qt::Key_A);
  if (key == 's' || key == kEscape) return key;
  for (const ui::KeyBinding& binding : ui::KeyLegend()) {
    if (binding.key == key) return key;
  }
  return -1;
}

}  // namespace

QString StatusHeading(const ui::ConsoleStatus& s) {
  QString text = QString::fromStdString(s.participant_code);
  if (s.session_number > 0) text += QString(", session %1").arg(s.session_number);
  if (s.set_number > 0) text += QString(", set %1 of %2").arg(s.set_number).arg(s.set_count);
  if (s.trial_number > 0) {
    text += QString(", trial %1 of %2").arg(s.trial_number).arg(s.trial_count);
  }
  return text;
}

QString StatusTrial(const ui::ConsoleStatus& s) {
  return QString("Trial time %1 / %2 s")
      .arg(s.trial_time_s, 0, 'f', 1)
      .arg(s.trial_duration_s, 0, 'f', 0);
}

QString StatusFigures(const ui::ConsoleStatus& s) {
  const QString pra = std::isnan(s.live_pra_percent)
                          ? QString::fromUtf8("\u2013")
                          : QString("%1 %").arg(s.live_pra_percent, 0, 'f', 0);
  return QString("Success: %1    Balanced now: %2    Balance time %3 s    PRA %4")
      .arg(s.success ? "yes" : "no")
      .arg(s.balanced_now ? "yes" : "no")
      .arg(s.balance_time_s, 0, 'f', 1)
      .arg(pra);
}

SessionPage::SessionPage(SessionPageOptions options, StationDialogs dialogs, QWidget* parent)
    : QWidget(parent),
      options_(std::move(options)),
      dialogs_(std::move(dialogs)),
      participant_(std::make_unique<ParticipantWindow>()) {
  setObjectName("session_page");
  auto* layout = new QHBoxLayout(this);
  form_ = new QWidget;
  BuildForm(form_);
  live_ = new QWidget;
  live_->setObjectName("live_view");
  live_->setFocusPolicy(Qt::StrongFocus);
  BuildLive(live_);
  layout->addWidget(form_, 0);
  layout->addWidget(live_, 1);
  view_ = std::make_unique<StationView>(
      [this] {
        QMetaObject::invokeMethod(
            this, [this] { ShowFrame(); }, Qt::QueuedConnection);
      },
      [this] { return participant_->Pointer(); });
  SetRunning(false);
}

SessionPage::~SessionPage() {
  if (worker_.joinable()) {
    interrupted_ = true;
    worker_.join();
  }
}

void SessionPage::BuildForm(QWidget* form) {
  // Mnemonics (Alt+letter) are unique on the page together with the tabs' (T, E, S, D);
  // StationWindow's test checks it. The tab order is the fields' order, top to bottom.
  const SessionRunOptions& defaults = options_.defaults;
  auto* layout = new QVBoxLayout(form);
  auto* who = new QGroupBox("Participant");
  auto* who_form = new QFormLayout(who);
  code_ = new QComboBox;
  code_->setEditable(true);
  code_->setObjectName("session_code");
  who_form->addRow("&Code:", code_);
  layout->addWidget(who);

  // The device and who is at the handle: `hsc session run`'s options (AddDeviceOptions), and
  // the values RunSession checks as it checks theirs.
  auto* device_box = new QGroupBox("Device");
  auto* device_form = new QFormLayout(device_box);
  device_ = new QComboBox;
  device_->setObjectName("session_device");
  device_->addItem("nact3d-device over DDS", "dds");
  device_->addItem("simulated arm in this program", "inprocess");
  device_->setCurrentIndex(std::max(0, device_->findData(QString::fromStdString(defaults.device))));
  device_form->addRow("De&vice:", device_);
  spawn_device_ = new QCheckBox("Start a &local nact3d-device");
  spawn_device_->setObjectName("session_spawn_device");
  spawn_device_->setChecked(defaults.spawn_device);
  device_form->addRow(spawn_device_);
  domain_ = new QSpinBox;
  domain_->setRange(0, 232);
  domain_->setObjectName("session_domain");
  domain_->setValue(defaults.domain);
  device_form->addRow("DDS do&main:", domain_);
  profile_ = new QLineEdit(QString::fromStdString(defaults.profile));
  profile_->setObjectName("session_profile");
  profile_->setPlaceholderText("empty: loopback only");
  device_form->addRow("DDS pro&file (XML):", profile_);
  // At a site the station's folder (--site, its key and grant: the station PC's identity, given
  // where `hsc station` is started) sets the domain and the DDS Security profile, and the robot
  // PC runs the device: shown, and the fields it replaces are off, as the options exclude them.
  if (!defaults.site.empty()) {
    auto* site = new QLabel(QString::fromStdString(defaults.site));
    site->setObjectName("session_site");
    site->setWordWrap(true);
    device_form->addRow("Site (DDS Security):", site);
    spawn_device_->setChecked(false);
    for (QWidget* replaced : std::initializer_list<QWidget*>{spawn_device_, domain_, profile_}) {
      replaced->setEnabled(false);
    }
  }
  clock_ = new QComboBox;
  clock_->setObjectName("session_clock");
  clock_->addItem("real time", "realtime");
  clock_->addItem("lockstep (simulated participants)", "lockstep");
  clock_->setCurrentIndex(std::max(0, clock_->findData(QString::fromStdString(defaults.clock))));
  device_form->addRow("Cloc&k:", clock_);
  // --arm: the robot (or the simulated participant below), or a person's mouse or gamepad on
  // the simulated arm; editable for the parameters ("mouse:spring=300").
  arm_ = new QComboBox;
  arm_->setEditable(true);
  arm_->setObjectName("session_arm");
  arm_->addItem("robot");
  arm_->addItem("mouse");
  arm_->addItem("gamepad");
  arm_->setCurrentText(QString::fromStdString(defaults.arm));
  device_form->addRow("At the &handle:", arm_);
  participant_model_ = new QLineEdit(QString::fromStdString(defaults.participant_model));
  participant_model_->setObjectName("session_participant_model");
  participant_model_->setPlaceholderText("synthetic:skill=0.5,seed=3; person:skill=0.5,seed=3");
  device_form->addRow("Simulated &participant:", participant_model_);
  layout->addWidget(device_box);

  auto* setup_box = new QGroupBox("Set-up (checked again by the device)");
  auto* setup_form = new QFormLayout(setup_box);
  arm_mass_ = new QDoubleSpinBox;
  arm_mass_->setObjectName("session_arm_mass");
  arm_mass_->setRange(-1000.0, 1000.0);
  arm_mass_->setDecimals(2);
  arm_mass_->setSuffix(" kg");
  arm_mass_->setValue(defaults.arm_mass_kg);
  setup_form->addRow("&Arm mass:", arm_mass_);
  inertia_ = new QDoubleSpinBox;
  inertia_->setObjectName("session_inertia");
  inertia_->setRange(-1000.0, 1000.0);
  inertia_->setDecimals(2);
  inertia_->setSuffix(" kg");
  inertia_->setValue(defaults.inertia_kg);
  setup_form->addRow("&Inertia:", inertia_);
  shoulder_ = new QLineEdit(
      QString::fromStdString(defaults.shoulder.empty() ? "0,-0.3,0" : defaults.shoulder));
  shoulder_->setObjectName("session_shoulder");
  setup_form->addRow("Sho&ulder X,Y,Z (m):", shoulder_);
  limits_ =
      new QLineEdit(QString::fromStdString(defaults.limits.empty() ? "-0.5,0.5" : defaults.limits));
  limits_->setObjectName("session_limits");
  setup_form->addRow("Limits left,&right (m):", limits_);
  layout->addWidget(setup_box);

  auto* run_box = new QGroupBox("Run");
  auto* run_form = new QFormLayout(run_box);
  force_ = new QCheckBox("Run &outside its window");
  force_->setObjectName("session_force");
  run_form->addRow(force_);
  force_reason_ = new QLineEdit;
  force_reason_->setObjectName("session_force_reason");
  run_form->addRow("Reaso&n:", force_reason_);
  unattended_ = new QCheckBox("Start and continue &without the keys (scripted)");
  unattended_->setObjectName("session_unattended");
  run_form->addRow(unattended_);
  start_ = new QPushButton("&Begin the session");
  start_->setObjectName("session_start");
  connect(start_, &QPushButton::clicked, this, [this] { Start(); });
  run_form->addRow(start_);
  layout->addWidget(run_box);
  error_ = new QLabel;
  error_->setObjectName("session_error");
  error_->setWordWrap(true);
  error_->setStyleSheet("color: #b00020; font-weight: bold");
  layout->addWidget(error_);
  layout->addStretch(1);
}

void SessionPage::BuildLive(QWidget* live) {
  auto* layout = new QVBoxLayout(live);
  heading_ = LargeLabel(22, "live_heading", true);
  state_label_ = LargeLabel(28, "live_state", true);
  trial_ = LargeLabel(20, "live_trial");
  figures_ = LargeLabel(18, "live_figures");
  device_mode_ = LargeLabel(18, "live_device");
  message_ = LargeLabel(18, "live_message", true);
  message_->setStyleSheet("color: #b00020");
  setup_ = LargeLabel(16, "live_setup");
  acknowledged_ = LargeLabel(16, "live_acknowledged");
  for (QLabel* label :
       {heading_, state_label_, trial_, figures_, device_mode_, message_, setup_, acknowledged_}) {
    layout->addWidget(label);
  }
  // A button for each of the console's keys, which work here too.
  auto* keys = new QGridLayout;
  int column = 0;
  for (const ui::KeyBinding& binding : ui::KeyLegend()) {
    auto* button = new QPushButton(QString("%1\n(%2)").arg(binding.label).arg(binding.key_name));
    button->setObjectName(QString("key_") + binding.xdotool_name);
    QFont font = button->font();
    font.setPointSize(14);
    font.setBold(binding.intent == OperatorIntent::kEmergencyStop);
    button->setFont(font);
    button->setMinimumHeight(56);
    if (binding.intent == OperatorIntent::kEmergencyStop) {
      button->setStyleSheet("background: #c62828; color: white");
    }
    const int key = binding.key;
    connect(button, &QPushButton::clicked, this, [this, key] { PressKey(key); });
    keys->addWidget(button, 0, column++);
    key_buttons_.push_back(button);
  }
  // The console's keys on the live view (SessionPage::eventFilter).
  live->installEventFilter(this);
  layout->addLayout(keys);

  auto* screens = new QHBoxLayout;
  screen_ = new QComboBox;
  screen_->setObjectName("participant_screen");
  for (QScreen* screen : QGuiApplication::screens()) {
    screen_->addItem(QString("%1 (%2x%3 at %4,%5)")
                         .arg(screen->name())
                         .arg(screen->geometry().width())
                         .arg(screen->geometry().height())
                         .arg(screen->geometry().x())
                         .arg(screen->geometry().y()));
  }
  auto* show = new QPushButton("Brin&g the participant window there");
  show->setObjectName("participant_show");
  connect(show, &QPushButton::clicked, this,
          [this] { participant_->ShowOnScreen(screen_->currentIndex()); });
  auto* screen_label = new QLabel("Displa&y for the participant:");
  screen_label->setBuddy(screen_);
  screens->addWidget(screen_label);
  screens->addWidget(screen_, 1);
  screens->addWidget(show);
  layout->addLayout(screens);

  console_image_ = new QLabel;
  console_image_->setObjectName("live_console_image");
  console_image_->setMinimumSize(480, 270);
  console_image_->setAlignment(Qt::AlignCenter);
  layout->addWidget(console_image_, 1);
  log_ = new QPlainTextEdit;
  log_->setObjectName("session_log");
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(2000);
  log_->setMaximumHeight(140);
  layout->addWidget(log_);
}

void SessionPage::Select(const QString& code, bool resume) {
  code_->setCurrentText(code);
  selected_code_ = code;
  resume_ = resume;
}

SessionRunOptions SessionPage::OptionsFromFields() const {
  // What the form has no field for stays as `hsc station` was started with.
  SessionRunOptions o = options_.defaults;
  o.db_path = options_.db_path;
  o.code = code_->currentText().trimmed().toStdString();
  o.device = device_->currentData().toString().toStdString();
  o.spawn_device = spawn_device_->isChecked();
  o.domain = domain_->value();
  o.clock = clock_->currentData().toString().toStdString();
  o.profile = profile_->text().trimmed().toStdString();
  o.arm = arm_->currentText().trimmed().toStdString();
  o.participant_model = participant_model_->text().trimmed().toStdString();
  o.arm_mass_kg = arm_mass_->value();
  o.inertia_kg = inertia_->value();
  o.shoulder = shoulder_->text().trimmed().toStdString();
  o.limits = limits_->text().trimmed().toStdString();
  o.force = force_->isChecked();
  o.force_reason = force_reason_->text().trimmed().toStdString();
  o.auto_start = unattended_->isChecked();
  o.operator_name = options_.operator_name;
  o.station = options_.station;
  // Resumed when Today said it was interrupted (and the code is still the one chosen there).
  o.resume = resume_ && code_->currentText().trimmed() == selected_code_;
  o.display = "station";
  o.view = view_.get();
  return o;
}

void SessionPage::Start() {
  if (worker_.joinable()) {
    if (!finished_) return;
    worker_.join();
  }
  error_->clear();
  log_->clear();
  message_->clear();
  acknowledged_->clear();
  SessionRunOptions options = OptionsFromFields();
  options.interrupted = &interrupted_;
  if (options.code.empty()) {
    error_->setText("Choose the participant's code first.");
    return;
  }
  finished_ = false;
  interrupted_ = false;
  SetRunning(true);
  participant_->show();
  // The console's keys act on the live view: it has the focus once the session starts, in
  // the operator's window, which stays the active one.
  window()->activateWindow();
  live_->setFocus();
  worker_ = std::thread([this, options] {
    LineStream out([this](const std::string& line) {
      const QString text = QString::fromStdString(line);
      QMetaObject::invokeMethod(
          this, [this, text] { AppendLog(text); }, Qt::QueuedConnection);
    });
    int code = 1;
    QString error;
    try {
      code = RunSession(options, out);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    out.flush();
    finished_ = true;
    QMetaObject::invokeMethod(
        this, [this, code, error] { Finished(code, error); }, Qt::QueuedConnection);
  });
}

void SessionPage::StopAndWait() {
  if (!worker_.joinable()) return;
  interrupted_ = true;
  worker_.join();
  finished_ = true;
  SetRunning(false);
}

void SessionPage::PressKey(int key) {
  if (!running()) {
    error_->setText("No session is running: start one first.");
    return;
  }
  const OperatorIntent intent = ui::MapKey(key, state_);
  const char* what = "that key";
  for (const ui::KeyBinding& binding : ui::KeyLegend()) {
    if (binding.key == key) what = binding.label;
  }
  if (intent == OperatorIntent::kNone) {
    message_->setText(QString("'%1' does nothing now (%2): %3")
                          .arg(what)
                          .arg(StateName(state_))
                          .arg(state_ == ui::RunnerState::kTrial ||
                                       state_ == ui::RunnerState::kRest ||
                                       state_ == ui::RunnerState::kCountdown
                                   ? "pause or abort the trial first"
                                   : "see the keys the state allows"));
    return;
  }
  if (intent == OperatorIntent::kAbortTrial &&
      !dialogs_.confirm(this, "Abort the trial",
                        "Abort the running trial? It is kept as aborted and runs again as the "
                        "next attempt.")) {
    return;
  }
  if (intent == OperatorIntent::kQuit &&
      !dialogs_.confirm(this, "End the session",
                        "End the session now? What was not run stays due (resume it later).")) {
    return;
  }
  if (intent == OperatorIntent::kAddNote) {
    const std::optional<QString> text =
        dialogs_.ask_text(this, "Add a note", "Note (empty: a marker at this moment):");
    if (!text) return;
    if (!text->trimmed().isEmpty()) {
      view_->PostNote(text->trimmed().toStdString());
      return;
    }
  }
  view_->Post(intent);
}

void SessionPage::ShowFrame() {
  std::optional<StationView::Frame> frame = view_->TakeFrame();
  if (!frame) return;
  const ui::ConsoleStatus& s = frame->status;
  state_ = s.runner_state;
  heading_->setText(StatusHeading(s));
  state_label_->setText(StateName(s.runner_state));
  trial_->setText(StatusTrial(s));
  figures_->setText(StatusFigures(s));
  QString device = QString("Device: %1").arg(QString::fromStdString(s.device_mode));
  if (!s.input_device.empty()) device += "    Input: " + QString::fromStdString(s.input_device);
  device_mode_->setText(device);
  if (!s.fault_text.empty()) message_->setText(QString::fromStdString(s.fault_text));
  QString setup;
  for (const std::string& line : s.setup_checklist) setup += QString::fromStdString(line) + "\n";
  setup += QString::fromStdString(s.setup_prompt);
  setup_->setText(setup.trimmed());
  if (const std::optional<std::string> text = view_->TakeAcknowledged()) {
    acknowledged_->setText(QString::fromStdString(*text));
  }
  // A key's button is live where the console's key would act (ui::MapKey).
  for (std::size_t i = 0; i < key_buttons_.size(); ++i) {
    key_buttons_[i]->setEnabled(ui::MapKey(ui::KeyLegend()[i].key, state_) !=
                                OperatorIntent::kNone);
  }
  participant_->SetFrame(frame->participant);
  console_image_->setPixmap(
      QPixmap::fromImage(frame->console)
          .scaled(console_image_->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation));
}

void SessionPage::AppendLog(const QString& line) {
  log_->appendPlainText(line);
  if (line.startsWith("runner: ")) message_->setText(line.mid(8));
}

void SessionPage::Finished(int exit_code, const QString& error) {
  ShowFrame();
  if (worker_.joinable()) worker_.join();
  SetRunning(false);
  if (!error.isEmpty()) {
    error_->setText(error);
  } else if (exit_code == kExitEndedEarly) {
    error_->setText("The session ended early; it stays due (resume it from Today).");
  } else if (exit_code == kExitNotStored) {
    error_->setText(
        "Trials ran that are not stored (see the log): free disk space, then resume the session "
        "from Today.");
  }
  state_ = ui::RunnerState::kDone;
  if (on_finished) on_finished(exit_code, error);
}

void SessionPage::SetRunning(bool running) {
  active_ = running;
  form_->setEnabled(!running);
  for (QPushButton* button : key_buttons_) button->setEnabled(running);
}

bool SessionPage::eventFilter(QObject* watched, QEvent* event) {
  if (watched == live_ && event->type() == QEvent::KeyPress) {
    const auto* key_event = static_cast<QKeyEvent*>(event);
    const int key = ConsoleKey(key_event->key());
    if (key >= 0 && key_event->modifiers() == Qt::NoModifier) {
      PressKey(key);
      return true;
    }
  }
  return QWidget::eventFilter(watched, event);
}

void SessionPage::closeEvent(QCloseEvent* event) {
  participant_->close();
  QWidget::closeEvent(event);
}

}  // namespace hsc::app::station
