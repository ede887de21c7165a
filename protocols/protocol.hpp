#pragma once

// A study protocol (ARCHITECTURE §6): groups and their allocation ratio, sessions → sets → trials,
// timing, the assistance of every (group, session, set), stratification factors, eligibility
// criteria, the consent form version, and the task, controller and metric parameters. The file
// format is documented field by field in protocols/FORMAT.md; load one with
// protocol_loader.hpp. A Protocol returned by the loader satisfies every rule FORMAT.md states.

#include <string>
#include <vector>

#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/protocols/settings.hpp"

namespace hsc::protocols {

struct Group {
  std::string id;    ///< Unique; used in allocation tables.
  std::string name;  ///< For people.
  int ratio = 1;     ///< Allocation ratio weight, > 0.
  int target = 1;    ///< Recruitment target (participants), > 0.
  bool operator==(const Group&) const = default;
};

struct SetSpec {
  std::string id;  ///< Unique within its session.
  int trials = 1;  ///< Trials in the set, > 0.
  bool operator==(const SetSpec&) const = default;
};

/// A session, due between earliest_day and latest_day after the first session's date
/// (day 0). The first session has day_offset 0 and the window [0, 0].
struct SessionSpec {
  std::string id;
  int day_offset = 0;    ///< Nominal day after the first session.
  int earliest_day = 0;  ///< Window start, ≤ day_offset.
  int latest_day = 0;    ///< Window end, ≥ day_offset.
  std::vector<SetSpec> sets;
  bool operator==(const SessionSpec&) const = default;
};

/// Seconds every trial and break takes (all > 0).
struct Timing {
  double trial_duration_s = 30.0;
  double countdown_s = 3.0;
  double rest_between_trials_s = 5.0;
  double rest_between_sets_s = 120.0;
  bool operator==(const Timing&) const = default;
};

/// The assistance of one (group, session, set). Combinations not listed are unassisted.
struct AssistanceEntry {
  std::string group_id;
  std::string session_id;
  std::string set_id;
  AssistanceSettings assistance;
  bool operator==(const AssistanceEntry&) const = default;
};

/// A stratification factor and its levels; strata are the combinations of levels.
struct StratificationFactor {
  std::string id;
  std::vector<std::string> levels;
  bool operator==(const StratificationFactor&) const = default;
};

enum class Hand { kLeft, kRight };
enum class HandRequirement { kAny, kLeft, kRight };

/// Inclusion criteria checked at enrolment (eligibility.hpp). Defaults: the paper's.
struct EligibilityCriteria {
  int age_min_years = 18;
  int age_max_years = 50;
  HandRequirement dominant_hand = HandRequirement::kRight;
  bool exclude_upper_limb_impairment = true;
  bool exclude_cognitive_impairment = true;
  bool operator==(const EligibilityCriteria&) const = default;
};

struct Protocol {
  std::string id;
  std::string name;
  std::string version;
  std::string consent_form_version;   ///< Consent must be given on exactly this form.
  bool unblind_operator = false;      ///< Whether `hsc enroll` may print the allocated group.
  Hand trained_limb = Hand::kLeft;    ///< The limb in the orthosis.
  std::vector<Group> groups;          ///< At least two.
  std::vector<SessionSpec> sessions;  ///< At least one; windows in increasing, disjoint order.
  Timing timing;
  std::vector<AssistanceEntry> assistance;
  std::vector<StratificationFactor> stratification;
  EligibilityCriteria eligibility;
  TaskSettings task;
  /// The task model (the file's `task` section) and the nominal controller: SAC, its cost, the
  /// upright LQR, the hand-over box and the filter period t_s.
  core::NominalControllerParams controller;
  /// Sampled at the filter period: sample_period_s is controller.period_s.
  core::MetricParams metrics;
  bool operator==(const Protocol&) const = default;
};

/// The group with this id, or nullptr.
const Group* FindGroup(const Protocol& protocol, const std::string& group_id);

/// Sum of the groups' ratios (the smallest balanced block).
int RatioSum(const Protocol& protocol);

/// The assistance of (group, session, set): the listed entry, or unassisted without a shadow.
AssistanceSettings AssistanceFor(const Protocol& protocol, const std::string& group_id,
                                 const std::string& session_id, const std::string& set_id);

const char* ToString(Hand hand);
const char* ToString(HandRequirement requirement);

}  // namespace hsc::protocols
