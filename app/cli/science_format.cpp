#include "hsc/app/cli/science_format.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <vector>

#include "hsc/app/cli/science_report.hpp"

namespace hsc::app::science {

// Fixed decimals; by default small values (|v| < 0.1) get three significant digits instead.
std::string Num(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buffer[64];
  if (decimals == 3 && v != 0.0 && std::abs(v) < 0.1) {
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
    return buffer;
  }
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

namespace {

// Degrees of freedom: whole numbers as such, Welch's fractional ones with two decimals.
std::string Df(double df) {
  if (!std::isfinite(df)) return "–";
  return df == std::floor(df) ? Num(df, 0) : Num(df, 2);
}

std::string Pval(double p) {
  if (!std::isfinite(p)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g", p);
  return buffer;
}

std::string MeanSd(const Summary& s, int decimals = 3) {
  if (s.n == 0) return "–";
  return Num(s.mean, decimals) + " (" + Num(s.sd, decimals) + ")";
}

std::string MeanSd(const std::optional<double>& mean, const std::optional<double>& sd,
                   int decimals = 3) {
  if (!mean) return "–";
  return Num(*mean, decimals) + (sd ? " (" + Num(*sd, decimals) + ")" : "");
}

std::string TestText(const TTest& t) {
  if (!t.valid) return "– | – | –";
  return Num(t.t, 3) + " | " + Df(t.df) + " | " + Pval(t.p);
}

std::string Stars(double p) {
  if (p < 0.001) return "***";
  if (p < 0.01) return "**";
  if (p < 0.05) return "*";
  return "";
}

nlohmann::json ToJson(const Summary& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"sd", s.sd}};
}
nlohmann::json ToJson(const TTest& t) {
  if (!t.valid) return nullptr;
  return {{"t", t.t}, {"df", t.df}, {"p", t.p}};
}
nlohmann::json ToJson(const std::optional<double>& v) {
  if (!v) return nullptr;
  return *v;
}
nlohmann::json ToJson(const EffectSize& e) {
  if (!e.valid) return nullptr;
  return {{"d", e.d}, {"ci_low", e.ci_low}, {"ci_high", e.ci_high}};
}
// A number, or null when it is not finite (JSON has no NaN).
nlohmann::json Finite(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}
nlohmann::json ToJson(const AnovaEffect& e, bool within) {
  nlohmann::json j = {{"df1", e.df1},
                      {"df2", e.df2},
                      {"ss", e.ss},
                      {"mse", e.mse},
                      {"F", e.f},
                      {"p", e.p},
                      {"partial_eta2", e.partial_eta2},
                      {"cohens_f", e.cohens_f},
                      {"generalized_eta2", e.generalized_eta2}};
  if (within) {
    j["p_gg"] = Finite(e.p_gg);
    j["p_hf"] = Finite(e.p_hf);
  }
  return j;
}
nlohmann::json ToJson(const PaperEffect& e) {
  return {{"F", ToJson(e.f)},
          {"df1", ToJson(e.df1)},
          {"df2", ToJson(e.df2)},
          {"p", ToJson(e.p)},
          {"p_text", e.p_text.empty() ? nlohmann::json(nullptr) : nlohmann::json(e.p_text)},
          {"mse", ToJson(e.mse)},
          {"cohens_f", ToJson(e.cohens_f)}};
}

std::string EffectText(const EffectSize& e) {
  if (!e.valid) return "–";
  return Num(e.d, 3) + " [" + Num(e.ci_low, 3) + ", " + Num(e.ci_high, 3) + "]";
}

void WriteComparison(std::ostringstream& md, const ComparisonTable& table,
                     const std::string& paper_source) {
  md << "### " << table.title << "\n\n";
  if (!table.no_data.empty()) {
    md << "No data: " << table.no_data << ".\n\n";
    return;
  }
  md << "n = " << table.unit_of_analysis << ". Δμ = " << table.b_label << " − " << table.a_label
     << "; " << table.test_name << " of the same difference (* p < 0.05, ** p < 0.01, *** p < "
     << "0.001). Paper: " << paper_source << ".\n\n";
  md << "| Measure | " << table.a_label << " μ (SD) | " << table.b_label
     << " μ (SD) | Δμ | t | df | p | paper " << table.a_label << " μ (SD) | paper " << table.b_label
     << " μ (SD) | paper Δμ | paper t | paper df | paper p |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ComparisonRow& r : table.rows) {
    const double delta = r.b.mean - r.a.mean;
    md << "| " << r.measure << " | " << MeanSd(r.a) << " | " << MeanSd(r.b) << " | " << Num(delta)
       << (r.test.valid ? Stars(r.test.p) : "") << " | " << TestText(r.test) << " | "
       << MeanSd(r.paper.mean_a, r.paper.sd_a) << " | " << MeanSd(r.paper.mean_b, r.paper.sd_b)
       << " | " << (r.paper.mean_a && r.paper.mean_b ? Num(*r.paper.mean_b - *r.paper.mean_a) : "–")
       << (r.paper.p ? Stars(*r.paper.p) : "") << " | " << (r.paper.t ? Num(*r.paper.t) : "–")
       << " | " << (r.paper.df ? Df(*r.paper.df) : "–") << " | "
       << (r.paper.p ? Pval(*r.paper.p) : "–") << " |\n";
  }
  md << "\n";
}

void WriteCorrelations(std::ostringstream& md, const std::vector<CorrelationTable>& tables,
                       const std::string& paper_source) {
  for (const CorrelationTable& table : tables) {
    md << "### " << table.title << "\n\n";
    if (!table.no_data.empty()) {
      md << "No data: " << table.no_data << ".\n\n";
      continue;
    }
    md << "Pearson's r of the trial's PRA (%) with the measure; two-sided p. Paper: "
       << (table.criterion == "ocip" ? paper_source : "reports these correlations for OCIP only")
       << ".\n\n";
    md << "| Measure | expected sign | n | r | p | sign as expected | paper r | paper p |\n";
    md << "|---|---|---|---|---|---|---|---|\n";
    for (const CorrelationRow& row : table.rows) {
      const Correlation& c = row.result;
      const bool as_expected = c.valid && ((row.expected_sign == '-') ? c.r < 0.0 : c.r > 0.0);
      md << "| " << row.measure << " | " << row.expected_sign << " | " << c.n << " | "
         << (c.valid ? Num(c.r) : "–") << " | " << (c.valid ? Pval(c.p) : "–") << " | "
         << (c.valid ? (as_expected ? "yes" : "no") : "–") << " | "
         << (row.paper_r ? Num(*row.paper_r) : "–") << " | "
         << (row.paper_p.empty() ? "–" : row.paper_p) << " |\n";
    }
    md << "\n";
  }
}

// A transcribed number as the paper prints it (no padding to three decimals).
std::string AsPrinted(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

std::string PaperF(const PaperEffect& e) {
  if (!e.f) return "–";
  return AsPrinted(*e.f) + " (" + Df(*e.df1) + ", " + Df(*e.df2) + ")";
}

std::string PaperP(const PaperEffect& e) {
  if (e.p) return Pval(*e.p);
  return e.p_text.empty() ? "–" : e.p_text;
}

void WriteAnova(std::ostringstream& md, const AnovaTable& table) {
  md << "**" << table.measure << "**";
  if (!table.no_data.empty()) {
    md << ": no data: " << table.no_data << ".\n\n";
    if (!table.dropped.empty()) {
      md << "Left out (incomplete blocks): ";
      for (std::size_t i = 0; i < table.dropped.size(); ++i) {
        md << (i ? "; " : "") << table.dropped[i];
      }
      md << ".\n\n";
    }
    return;
  }
  const MixedAnova& a = table.result;
  md << " (" << table.training << " " << table.training_label << ", " << table.control
     << " control participants; " << table.design << ")\n\n";
  md << "| effect | df | F | p | MSE | partial η² | Cohen's f | generalised η² | p (GG) | p (HF) "
        "| paper F (df) | paper p | paper MSE | paper f |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const struct {
    const char* name;
    const AnovaEffect& e;
    const PaperEffect& paper;
    bool within;
  } rows[] = {{"group", a.group, table.paper_group, false},
              {"block", a.block, table.paper_block, true},
              {"group × block", a.interaction, table.paper_interaction, true}};
  for (const auto& r : rows) {
    md << "| " << r.name << " | " << Df(r.e.df1) << ", " << Df(r.e.df2) << " | " << Num(r.e.f)
       << " | " << Pval(r.e.p) << Stars(r.e.p) << " | " << Num(r.e.mse) << " | "
       << Num(r.e.partial_eta2) << " | " << Num(r.e.cohens_f) << " | " << Num(r.e.generalized_eta2)
       << " | " << (r.within ? Pval(r.e.p_gg) : "–") << " | " << (r.within ? Pval(r.e.p_hf) : "–")
       << " | " << PaperF(r.paper) << " | " << PaperP(r.paper) << " | "
       << (r.paper.mse ? AsPrinted(*r.paper.mse) : "–") << " | "
       << (r.paper.cohens_f ? AsPrinted(*r.paper.cohens_f) : "–") << " |\n";
  }
  const Sphericity& s = a.sphericity;
  md << "\nSphericity of the " << a.levels << " blocks: ";
  if (s.valid) {
    md << "Mauchly's W = " << Num(s.w) << ", χ²(" << Df(s.df) << ") = " << Num(s.chi2)
       << ", p = " << Pval(s.p) << "; ";
  } else {
    md << "Mauchly's test needs at least as many participants beyond the groups as contrasts ("
       << a.levels - 1 << "); ";
  }
  md << "Greenhouse–Geisser ε = " << Num(s.gg_epsilon) << ", Huynh–Feldt ε = " << Num(s.hf_epsilon)
     << ".";
  if (!table.dropped.empty()) {
    md << " Left out (incomplete blocks): ";
    for (std::size_t i = 0; i < table.dropped.size(); ++i) {
      md << (i ? "; " : "") << table.dropped[i];
    }
    md << ".";
  }
  md << "\n\n";
}

void WriteParticipantLevel(std::ostringstream& md, const ComparisonTable& table) {
  md << "### " << table.title << "\n\n";
  if (!table.no_data.empty()) {
    md << "No data: " << table.no_data << ".\n\n";
    return;
  }
  md << "Effect size: " << table.effect_name << ". Participant means: " << table.test_name
     << " of one mean per participant.\n\n";
  md << "| Measure | unit of the test above | d [95 % CI] | participants | " << table.a_label
     << " μ (SD) | " << table.b_label << " μ (SD) | t | df | p | d [95 % CI] |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ComparisonRow& r : table.rows) {
    md << "| " << r.measure << " | " << (r.participant_means ? "trials (pooled)" : "participants")
       << " | " << EffectText(r.effect) << " | ";
    if (!r.participant_means) {
      md << "(the row above is per participant) | – | – | – | – | – | – |\n";
      continue;
    }
    const ParticipantMeans& pm = *r.participant_means;
    md << pm.a.n << " / " << pm.b.n << " | " << MeanSd(pm.a) << " | " << MeanSd(pm.b) << " | "
       << TestText(pm.test) << (pm.test.valid ? Stars(pm.test.p) : "") << " | "
       << EffectText(pm.effect) << " |\n";
  }
  md << "\n";
}

}  // namespace

std::string FormatMarkdown(const ScienceReport& report) {
  std::ostringstream md;
  md << "# Science report: study " << report.study_code << "\n\n";
  md << report.participants << " participants, " << report.trials
     << " complete trials (the last complete attempt of each). Means (SD); PRA in percent of "
        "actions. Paper values are transcribed from the reference paper's Results section; "
        "\"–\" where it reports none. The ergodic metric is computed on ARCHITECTURE §3's domain "
        "(θ in [−π, π], θ̇ in [−10, 10] rad/s); the paper states no domain or normalisation, "
        "and on a unit square the same trajectories score 40π ≈ 126 times higher (core/README.md): "
        "compare its differences and tests with the paper's, not its means.\n\n";

  md << "## 1. Assistance: OCIP study\n\n";
  WriteComparison(md, report.ocip_assistance,
                  "Table \"tab:assist\" (n = 40, paired t tests; success rate df 39)");

  md << "## 2. Assistance and training: MIG study\n\n";
  WriteComparison(md, report.mig_set2,
                  "§Task-based Assistance, MIG study (Welch t tests, trials pooled per group)");
  WriteComparison(md, report.mig_set1, "§Task-based Assistance, MIG study baseline (t and p only)");
  md << "### MIG study: sets 1 and 3 by blocks of five trials\n\n";
  md << "Mean (SD) over the group's trials in each block. Paper: figure \"fig:MIGanova\" only "
        "(no numbers); its ANOVAs found block significant for every measure and the group × "
        "block interaction significant for time to success (p = 0.0135), RMS error (p = 0.004) "
        "and the ergodic metric (p = 0.030), not for balance time.\n\n";
  for (const BlockTable& table : report.mig_blocks) {
    md << "**" << table.measure << "**";
    if (!table.no_data.empty()) {
      md << ": no data: " << table.no_data << ".\n\n";
      continue;
    }
    md << "\n\n| set | block | trials | training μ (SD) | control μ (SD) "
          "|\n|---|---|---|---|---|\n";
    for (const BlockRow& r : table.rows) {
      md << "| " << r.set_number << " | " << r.block << " (trials " << 5 * (r.block - 1) + 1 << "–"
         << 5 * r.block << ") | " << r.training.n << " / " << r.control.n << " | "
         << MeanSd(r.training) << " | " << MeanSd(r.control) << " |\n";
    }
    md << "\n";
  }

  md << "## 3. PRA of MIG vs OCIP (as recorded)\n\n";
  if (!report.pra.no_data.empty()) {
    md << "No data: " << report.pra.no_data << ".\n\n";
  } else {
    md << "| criterion | applied or shadow | trials | PRA % μ (SD) |\n|---|---|---|---|\n";
    for (const PraRow& r : report.pra.rows) {
      md << "| " << r.criterion << " | " << r.source << " | " << r.pra_percent.n << " | "
         << MeanSd(r.pra_percent, 1) << " |\n";
    }
    md << "\nPaper (§Acceptance Criteria): in the MIG study the criterion was met much more "
          "often and actions were rejected less often than in the OCIP study (no numbers "
          "given). ";
    if (report.pra.mig_minus_ocip.valid) {
      md << "Here, applied MIG − applied OCIP: Welch t = " << Num(report.pra.mig_minus_ocip.t)
         << ", df = " << Df(report.pra.mig_minus_ocip.df)
         << ", p = " << Pval(report.pra.mig_minus_ocip.p)
         << "; MIG rejects less often: " << (report.pra.mig_minus_ocip.t < 0.0 ? "yes" : "no")
         << ".\n\n";
    } else {
      md << "Here: not both criteria were applied in this study, so the recorded PRAs cannot be "
            "compared; see section 5 for both criteria on the same trials.\n\n";
    }
  }

  md << "## 4. PRA against skill and performance\n\n";
  WriteCorrelations(md, report.initial_skill, "Table \"tab:initskill\" (OCIP)");
  WriteCorrelations(md, report.current_performance, "Table \"tab:currperf\" (OCIP)");

  md << "## 5. Criteria compared on identical inputs (offline re-evaluation)\n\n";
  if (!report.criteria) {
    md << "Not computed (--skip-criteria).\n\n";
  } else if (!report.criteria->no_data.empty()) {
    md << "No data: " << report.criteria->no_data << ".\n\n";
  } else {
    const CriteriaComparison& c = *report.criteria;
    md << "Every complete trial's recorded states and u_user judged by each criterion, the "
          "nominal controller re-run along the recorded states (the trajectory is the recorded "
          "one, whichever criterion was live). PRA % per trial with at least one action; "
          "pooled = Σ rejected / Σ actions. Skill bins by "
       << c.skill_source << ". " << c.trials_reevaluated << " trials re-evaluated; the live "
       << "decisions were reproduced exactly on " << c.live_reproduced << " of " << c.live_checked
       << " trials whose recorded applied or shadow criterion is one of the "
       << "four.\n\n";
    md << "| skill bin | participants | trials |";
    for (const char* name : kCriterionNames) md << " " << name << " μ (SD) [pooled] |";
    md << "\n|---|---|---|---|---|---|---|\n";
    for (const CriteriaBin& b : c.bins) {
      md << "| " << b.label << " | " << b.participants << " | " << b.trials << " |";
      for (std::size_t k = 0; k < kCriteria; ++k) {
        md << " " << MeanSd(b.pra_percent[k], 1) << " [" << Num(b.pooled_percent[k], 1) << "] |";
      }
      md << "\n";
    }
    md << "\nDoes MIG reject less often than OCIP (the paper's finding)? Paired over the same "
          "trials, Δ = MIG − OCIP in percentage points:\n\n";
    md << "| skill bin | comparison | Δ PRA (pp) | t | df | p | MIG rejects less often |\n";
    md << "|---|---|---|---|---|---|---|\n";
    for (const CriteriaBin& b : c.bins) {
      for (std::size_t m = 0; m < 2; ++m) {
        for (std::size_t o = 0; o < 2; ++o) {
          const double d = b.mean_difference[m][o];
          md << "| " << b.label << " | " << kCriterionNames[m] << " vs " << kCriterionNames[2 + o]
             << " | " << Num(d, 1) << " | " << TestText(b.mig_minus_ocip[m][o]) << " | "
             << (std::isfinite(d) ? (d < 0.0 ? "yes" : "no") : "–") << " |\n";
        }
      }
    }
    md << "\n";
  }

  md << "## 6. Training effect: MIG study (skill acquisition)\n\n";
  WriteComparison(md, report.mig_set3,
                  "no t tests of set 3 (the paper tests it in its ANOVAs below); Welch as for sets "
                  "1 and 2");
  md << "### MIG study: group × block ANOVAs (sets 1 and 3)\n\n";
  md << "Mixed design: group between participants, the blocks of five trials of sets 1 and 3 "
        "within (set 2, the assisted set, left out as the paper does), on each participant's mean "
        "of each block (aov(y ~ group * block + Error(participant / block)) in R). MSE is the "
        "error mean square of the effect's stratum; Cohen's f = √(η²_p / (1 − η²_p)); p (GG) and p "
        "(HF) are the block effects' p with the Greenhouse–Geisser and Huynh–Feldt corrections. A "
        "participant without every block complete is left out and named. Paper: §\"MIG Study: "
        "Skill Acquisition\"; its df are not consistent with one analysis of its n = 28 (10 "
        "control, "
        "18 training): F(11,286) for the block effects means 11 × (N − 2) = 286, N = 28, while "
        "F(1,25) for the group means N − 2 = 25, N = 27.\n\n";
  for (const AnovaTable& table : report.mig_anova) WriteAnova(md, table);

  md << "## 7. Training effect: OCIP study (short-term retention)\n\n";
  WriteComparison(md, report.ocip_retention,
                  "§\"OCIP Study: Short-term Retention\" (Student's t, trials pooled per group: "
                  "t(988) = 33 participants × 30 trials − 2)");
  md << "### OCIP study: group × block ANOVAs (second session)\n\n";
  md << "Mixed design: trained vs control between participants, the blocks of five trials of "
        "the second session within; as in section 6. Paper: §\"OCIP Study: Short-term "
        "Retention\", its 2 × 6 ANOVAs (df consistent with 20 trained + 13 control). The "
        "paper's MSE differs between the block effect and the interaction, which share one error "
        "term, and its Cohen's f is smaller than √(F · df1 / df2) (0.08 against 0.20 for its "
        "F(1,31) = 1.202): neither can be derived from its F and df, so compare F and p.\n\n";
  for (const AnovaTable& table : report.ocip_anova) WriteAnova(md, table);

  md << "## 8. Effect sizes and participant-level analyses\n\n";
  md << "The paper's trial tests treat every trial as independent, which overstates "
        "significance: the trials of one participant are not independent. Beside each trial-pooled "
        "comparison (its effect size in the third column), the same comparison on one mean per "
        "participant. Success rates are per participant already. No mixed model is fitted: every "
        "statistic here is one R's base package stats computes, and is checked against it; R's "
        "mixed-model packages are not part of Debian's r-base-core.\n\n";
  for (const ComparisonTable* table : {&report.ocip_assistance, &report.mig_set1, &report.mig_set2,
                                       &report.mig_set3, &report.ocip_retention}) {
    WriteParticipantLevel(md, *table);
  }
  md << "### PRA and correlations\n\n";
  if (report.pra.mig_minus_ocip_d.valid) {
    md << "Applied PRA, MIG − OCIP: Cohen's d = " << EffectText(report.pra.mig_minus_ocip_d)
       << " (trials).\n\n";
  }
  if (report.criteria && report.criteria->no_data.empty()) {
    md << "Criteria on identical inputs (section 5), MIG − OCIP paired over the same trials: "
          "Cohen's d_z [95 % CI, noncentral t]:\n\n";
    md << "| skill bin | comparison | d_z [95 % CI] |\n|---|---|---|\n";
    for (const CriteriaBin& b : report.criteria->bins) {
      for (std::size_t m = 0; m < 2; ++m) {
        for (std::size_t o = 0; o < 2; ++o) {
          md << "| " << b.label << " | " << kCriterionNames[m] << " vs " << kCriterionNames[2 + o]
             << " | " << EffectText(b.mig_minus_ocip_dz[m][o]) << " |\n";
        }
      }
    }
    md << "\n";
  }
  md << "Pearson's r with its 95 % CI (Fisher's z), trials pooled:\n\n";
  md << "| table | measure | n | r [95 % CI] |\n|---|---|---|---|\n";
  for (const std::vector<CorrelationTable>* tables :
       {&report.initial_skill, &report.current_performance}) {
    for (const CorrelationTable& t : *tables) {
      for (const CorrelationRow& row : t.rows) {
        if (!row.result.valid) continue;
        md << "| " << t.title << " | " << row.measure << " | " << row.result.n << " | "
           << Num(row.result.r) << " [" << Num(row.result.ci_low) << ", " << Num(row.result.ci_high)
           << "] |\n";
      }
    }
  }
  md << "\n";
  return md.str();
}

std::string FormatJson(const ScienceReport& report) {
  using nlohmann::json;
  auto comparison = [](const ComparisonTable& t) {
    json j = {{"title", t.title}, {"a", t.a_label}, {"b", t.b_label}, {"test", t.test_name}};
    if (!t.no_data.empty()) {
      j["no_data"] = t.no_data;
      return j;
    }
    j["n"] = t.unit_of_analysis;
    j["rows"] = json::array();
    for (const ComparisonRow& r : t.rows) {
      j["rows"].push_back({{"measure", r.measure},
                           {"a", ToJson(r.a)},
                           {"b", ToJson(r.b)},
                           {"delta", r.b.mean - r.a.mean},
                           {"test", ToJson(r.test)},
                           {"paper",
                            {{"mean_a", ToJson(r.paper.mean_a)},
                             {"sd_a", ToJson(r.paper.sd_a)},
                             {"mean_b", ToJson(r.paper.mean_b)},
                             {"sd_b", ToJson(r.paper.sd_b)},
                             {"t", ToJson(r.paper.t)},
                             {"df", ToJson(r.paper.df)},
                             {"p", ToJson(r.paper.p)}}},
                           {"effect_size", ToJson(r.effect)},
                           {"participant_means", nullptr}});
      if (r.participant_means) {
        const ParticipantMeans& pm = *r.participant_means;
        j["rows"].back()["participant_means"] = {{"a", ToJson(pm.a)},
                                                 {"b", ToJson(pm.b)},
                                                 {"test", ToJson(pm.test)},
                                                 {"effect_size", ToJson(pm.effect)}};
      }
    }
    j["effect_size_method"] = t.effect_name;
    return j;
  };
  auto anovas = [](const std::vector<AnovaTable>& tables) {
    json list = json::array();
    for (const AnovaTable& t : tables) {
      json j = {{"title", t.title},
                {"measure", t.measure},
                {"design", t.design},
                {"levels", t.levels},
                {"dropped", t.dropped},
                {"participants", {{"training", t.training}, {"control", t.control}}},
                {"paper",
                 {{"group", ToJson(t.paper_group)},
                  {"block", ToJson(t.paper_block)},
                  {"group_x_block", ToJson(t.paper_interaction)}}}};
      if (!t.no_data.empty()) {
        j["no_data"] = t.no_data;
      } else {
        const MixedAnova& a = t.result;
        j["effects"] = {{"group", ToJson(a.group, false)},
                        {"block", ToJson(a.block, true)},
                        {"group_x_block", ToJson(a.interaction, true)}};
        const Sphericity& s = a.sphericity;
        j["sphericity"] = {{"W", s.valid ? json(s.w) : json(nullptr)},
                           {"chi2", s.valid ? json(s.chi2) : json(nullptr)},
                           {"df", s.df},
                           {"p", s.valid ? json(s.p) : json(nullptr)},
                           {"gg_epsilon", s.gg_epsilon},
                           {"hf_epsilon", s.hf_epsilon}};
      }
      list.push_back(std::move(j));
    }
    return list;
  };
  auto correlations = [](const std::vector<CorrelationTable>& tables) {
    json list = json::array();
    for (const CorrelationTable& t : tables) {
      json j = {{"title", t.title}, {"criterion", t.criterion}};
      if (!t.no_data.empty()) j["no_data"] = t.no_data;
      j["rows"] = json::array();
      for (const CorrelationRow& r : t.rows) {
        j["rows"].push_back({{"measure", r.measure},
                             {"expected_sign", std::string(1, r.expected_sign)},
                             {"n", r.result.n},
                             {"r", r.result.valid ? json(r.result.r) : json(nullptr)},
                             {"p", r.result.valid ? json(r.result.p) : json(nullptr)},
                             {"ci_low", r.result.valid ? Finite(r.result.ci_low) : json(nullptr)},
                             {"ci_high", r.result.valid ? Finite(r.result.ci_high) : json(nullptr)},
                             {"paper_r", ToJson(r.paper_r)},
                             {"paper_p", r.paper_p.empty() ? json(nullptr) : json(r.paper_p)}});
      }
      list.push_back(std::move(j));
    }
    return list;
  };
  json j;
  j["study"] = report.study_code;
  j["participants"] = report.participants;
  j["trials"] = report.trials;
  j["ocip_assistance"] = comparison(report.ocip_assistance);
  j["mig_set1"] = comparison(report.mig_set1);
  j["mig_set2"] = comparison(report.mig_set2);
  j["mig_blocks"] = json::array();
  for (const BlockTable& t : report.mig_blocks) {
    json b = {{"measure", t.measure}};
    if (!t.no_data.empty()) b["no_data"] = t.no_data;
    b["rows"] = json::array();
    for (const BlockRow& r : t.rows) {
      b["rows"].push_back({{"set", r.set_number},
                           {"block", r.block},
                           {"training", ToJson(r.training)},
                           {"control", ToJson(r.control)}});
    }
    j["mig_blocks"].push_back(std::move(b));
  }
  j["pra"] = {{"rows", json::array()},
              {"mig_minus_ocip", ToJson(report.pra.mig_minus_ocip)},
              {"mig_minus_ocip_effect_size", ToJson(report.pra.mig_minus_ocip_d)}};
  if (!report.pra.no_data.empty()) j["pra"]["no_data"] = report.pra.no_data;
  for (const PraRow& r : report.pra.rows) {
    j["pra"]["rows"].push_back(
        {{"criterion", r.criterion}, {"source", r.source}, {"pra_percent", ToJson(r.pra_percent)}});
  }
  j["mig_set3"] = comparison(report.mig_set3);
  j["ocip_retention"] = comparison(report.ocip_retention);
  j["mig_anova"] = anovas(report.mig_anova);
  j["ocip_anova"] = anovas(report.ocip_anova);
  j["initial_skill"] = correlations(report.initial_skill);
  j["current_performance"] = correlations(report.current_performance);
  if (report.criteria) {
    const CriteriaComparison& c = *report.criteria;
    json k = {{"skill_source", c.skill_source},
              {"trials_reevaluated", c.trials_reevaluated},
              {"live_checked", c.live_checked},
              {"live_reproduced", c.live_reproduced},
              {"bins", json::array()}};
    if (!c.no_data.empty()) k["no_data"] = c.no_data;
    for (const CriteriaBin& b : c.bins) {
      json bin = {{"label", b.label}, {"participants", b.participants}, {"trials", b.trials}};
      for (std::size_t i = 0; i < kCriteria; ++i) {
        bin["criteria"][kCriterionNames[i]] = {{"pra_percent", ToJson(b.pra_percent[i])},
                                               {"pooled_percent", b.pooled_percent[i]}};
      }
      for (std::size_t m = 0; m < 2; ++m) {
        for (std::size_t o = 0; o < 2; ++o) {
          const std::string name = std::string(kCriterionNames[m]) + " - " + kCriterionNames[2 + o];
          bin["mig_minus_ocip"][name] = {{"mean_difference_pp", b.mean_difference[m][o]},
                                         {"test", ToJson(b.mig_minus_ocip[m][o])},
                                         {"effect_size", ToJson(b.mig_minus_ocip_dz[m][o])},
                                         {"mig_rejects_less", b.mean_difference[m][o] < 0.0}};
        }
      }
      k["bins"].push_back(std::move(bin));
    }
    j["criteria"] = std::move(k);
  } else {
    j["criteria"] = nullptr;
  }
  return j.dump(2);
}

}  // namespace hsc::app::science
