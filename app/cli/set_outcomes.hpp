#pragma once

// The per-set outcome table of `hsc session run`, `hsc demo` and `hsc simulate`: means of the
// complete trials of a set (or of a group's set in a study), from the metrics the database
// stored with each trial. Aborted and incomplete attempts are left out; their repeats count.

#include <optional>
#include <string>

#include "hsc/storage/records.hpp"

namespace hsc::app {

class SetOutcomes {
 public:
  /// Adds a trial; returns false (and adds nothing) unless it is complete.
  bool Add(const storage::TrialRecord& trial);

  int trials() const { return trials_; }
  /// The set's assistance (as the last added trial stored it).
  const std::string& assistance() const { return assistance_; }
  /// Means over the complete trials; 0 when there are none.
  double success_rate() const { return Mean(success_); }
  double balance_time_s() const { return Mean(balance_s_); }
  /// A trial without success counts its whole duration (the metric's own convention).
  double time_to_success_s() const { return Mean(time_to_success_s_); }
  /// The mean PRA (%) of the applied criterion, or of the shadow criterion in unassisted sets;
  /// empty when no trial stored either.
  std::optional<double> pra_percent() const;
  /// pra_percent() with `decimals` decimals, or "-" when empty.
  std::string PraText(int decimals) const;

 private:
  double Mean(double sum) const { return trials_ > 0 ? sum / trials_ : 0.0; }

  int trials_ = 0;
  double success_ = 0.0;
  double balance_s_ = 0.0;
  double time_to_success_s_ = 0.0;
  double pra_sum_ = 0.0;
  int pra_n_ = 0;
  std::string assistance_;
};

}  // namespace hsc::app
