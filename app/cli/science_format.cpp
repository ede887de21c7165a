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
                             {"p", ToJson(r.paper.p)}}}});
    }
    return j;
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
  j["pra"] = {{"rows", json::array()}, {"mig_minus_ocip", ToJson(report.pra.mig_minus_ocip)}};
  if (!report.pra.no_data.empty()) j["pra"]["no_data"] = report.pra.no_data;
  for (const PraRow& r : report.pra.rows) {
    j["pra"]["rows"].push_back(
        {{"criterion", r.criterion}, {"source", r.source}, {"pra_percent", ToJson(r.pra_percent)}});
  }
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
