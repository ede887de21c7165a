#include "hsc/app/cli/check_timing_measurements.hpp"

#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <span>
#include <system_error>

#include "hsc/app/cli/station.hpp"
#include "hsc/base/sha256.hpp"
#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/trial_store.hpp"

namespace hsc::app::check_timing {
namespace {

/// A scratch folder removed on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "hsc-check-timing-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw CommandError("cannot create a temporary folder in " +
                         std::filesystem::temp_directory_path().string());
    }
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

storage::SampleRecord FilterSample(std::int64_t i) {
  const double x = static_cast<double>(i);
  storage::SampleRecord s;
  s.t_s = x / 60.0;
  s.theta_rad = std::sin(0.01 * x);
  s.theta_dot_rad_s = std::cos(0.02 * x) * 3.0;
  s.x_c_m = 0.1 * std::sin(0.005 * x);
  s.x_c_dot_m_s = 0.1 * std::cos(0.005 * x);
  s.u_user_m_s2 = std::sin(x) * 7.0;
  s.u_c_m_s2 = std::cos(x) * 5.0;
  s.accepted = i % 4 != 0;
  s.u_applied_m_s2 = s.accepted ? s.u_user_m_s2 : 0.0;
  s.criterion_value = -0.5 + 1e-3 * x;
  s.shadow_accepted = i % 3 == 0;
  s.shadow_value = 1e-3 * x;
  s.handle_force_n = 12.5 * std::sin(0.3 * x);
  return s;
}

core::DeviceSample DeviceSampleAt(std::int64_t i) {
  const double x = static_cast<double>(i);
  core::DeviceSample d;
  d.time_s = x / 1000.0;
  d.p_m = 0.1 * std::sin(0.001 * x);
  d.v_mps = 0.1 * std::cos(0.001 * x);
  d.a_mps2 = -1e-4 * std::sin(0.001 * x);
  d.force_n[0] = 5.0 * std::sin(0.01 * x);
  d.u_user_mps2 = 0.4 * std::cos(0.01 * x);
  d.faults = static_cast<std::uint32_t>(i % 7);
  return d;
}

/// A study with one participant and a running session, the way the station stores them.
std::int64_t MakeTimingSession(storage::Database& db) {
  const storage::Actor actor{"hsc check-timing", "timing self-test"};
  storage::StudyRecord study;
  study.code = "check-timing";
  study.title = "Timing self-test";
  study.protocol_json = R"({"name": "check-timing", "groups": ["control"]})";
  const storage::StudyRecord stored = db.CreateStudy(study, actor);
  const std::vector<storage::AllocationRow> rows = {{"all", 1, "control"}};
  db.ImportAllocationTable(stored.id, rows, base::Sha256Hex("all,1,control\n"), actor);
  storage::ParticipantRecord p;
  p.study_id = stored.id;
  p.code = "T-001";
  p.sex = "X";
  p.age_band = "18-29";
  p.handedness = "right";
  p.stratum = "all";
  p.consent_version = "timing";
  const storage::ParticipantRecord participant = db.EnrolParticipant(p, actor);
  storage::SessionRecord s;
  s.participant_id = participant.id;
  s.session_number = 1;
  s.operator_name = "hsc check-timing";
  s.station = "check-timing";
  s.software_version = HSC_SOFTWARE_VERSION;
  return db.StartSession(s, actor).id;
}

storage::TrialRecord TimingTrial(std::int64_t session_id, int number) {
  storage::TrialRecord t;
  t.session_id = session_id;
  t.set_number = 1;
  t.trial_number = number;
  t.attempt = 1;
  t.assistance = "mig";
  t.shadow_criterion = "ocip";
  t.parameters_json = R"({"t_s": 0.0166667, "duration_s": 30})";
  return t;
}

storage::TrialOutcome TimingOutcome() {
  storage::TrialOutcome o;
  o.status = core::TrialStatus::kComplete;
  core::TrialMetrics& m = o.metrics.emplace();
  m.success = true;
  m.time_to_success_s = 12.5;
  m.balance_time_s = 0.4;
  m.rms_error = 0.6;
  m.ergodic_metric = 0.3;
  m.pra = 0.25;
  m.shadow_pra = 0.3;
  m.actions = 1800;
  m.rejected_actions = 450;
  m.shadow_rejected_actions = 540;
  o.timing.ticks = 1800;
  o.timing.tick_period_mean_s = 1.0 / 60.0;
  o.actor = {"hsc check-timing", ""};
  return o;
}

}  // namespace

void MeasureStorageFigures(const CheckTimingOptions& o,
                           const std::map<std::string, TimingBudget>& budgets,
                           std::vector<Figure>* figures) {
  const ScratchDir dir;
  storage::Database db = storage::Database::Open(dir.path() / "check-timing.db");
  const std::int64_t session = MakeTimingSession(db);
  storage::TrialStore store(db.connection());

  std::vector<storage::SampleRecord> filter;
  for (std::int64_t i = 0; i < 60; ++i) filter.push_back(FilterSample(i));
  std::vector<core::DeviceSample> device;
  for (std::int64_t i = 0; i < 1000; ++i) device.push_back(DeviceSampleAt(i));

  // Chunk commit: what the writer thread does once a second (encode the device batch, one
  // transaction, fsync), through one long trial.
  std::vector<double> commit_us;
  const std::int64_t trial = store.Begin(TimingTrial(session, 1));
  for (int c = 0; c < o.chunks; ++c) {
    const auto begin = Clock::now();
    const storage::DeviceSampleChunk encoded =
        storage::EncodeDeviceChunk(device, storage::DeviceEncoding::kRawFloat32);
    store.AppendChunk(trial, std::int64_t{c} * 60, filter, &encoded, c);
    commit_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - begin).count());
  }
  store.Finish(trial, TimingOutcome(), 0, 0);

  // Trial close: the last half second of samples, then status, metrics and timing QC.
  std::vector<double> close_us;
  for (int t = 0; t < o.trial_closes; ++t) {
    const std::int64_t id = store.Begin(TimingTrial(session, t + 2));
    const auto begin = Clock::now();
    const storage::DeviceSampleChunk encoded = storage::EncodeDeviceChunk(
        std::span(device).first(500), storage::DeviceEncoding::kRawFloat32);
    store.AppendChunk(id, 0, std::span(filter).first(30), &encoded, 0);
    store.Finish(id, TimingOutcome(), 0, 0);
    close_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - begin).count());
  }

  figures->push_back(MillisecondFigure(
      "chunk_commit", commit_us, {"chunks", o.chunks}, budgets,
      "1 s: 60 filter + 1000 device samples, one transaction, temporary database"));
  figures->push_back(MillisecondFigure("trial_close", close_us, {"trials", o.trial_closes}, budgets,
                                       "last 0.5 s of samples, status, metrics and timing QC"));
}

}  // namespace hsc::app::check_timing
