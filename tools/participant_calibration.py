#!/usr/bin/env python3
"""The participant model's fit and held-out tables (device/README.md, "Calibration").

Reads the science reports (`hsc report --science`, science-report.json) of a simulated OCIP
study and a simulated MIG study and prints two Markdown tables:

  fit       the unassisted numbers the cohorts were fitted to (the OCIP study's unassisted
            column; the MIG study's control group, unassisted in all three sets);
  held out  everything else the paper reports that the model was never tuned to (the OCIP
            assisted column, MIG set 2 training vs control, the block effect, the OCIP week-2
            retention difference, PRA against initial skill and against the trial's own
            performance).

Each row: the paper's value, the simulated one, and whether the simulated value lies within the
paper's SD (for means), has the paper's sign and significance (for differences and
correlations), or falls in the stated target range.

  tools/participant_calibration.py --ocip OCIP/science-report.json --mig MIG/science-report.json
"""

import argparse
import json
import sys


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"participant_calibration: cannot read {path}: {e}")


def row(rows, measure):
    for r in rows:
        if r["measure"] == measure:
            return r
    sys.exit(f"participant_calibration: no row '{measure}' in the report")


def fmt(x, digits=3):
    if x is None:
        return "–"
    if isinstance(x, str):
        return x
    if abs(x) >= 100 or (abs(x) < 0.001 and x != 0):
        return f"{x:.3g}"
    return f"{x:.{digits}f}"


def within_sd(sim, target, sd):
    if sim is None or target is None or sd is None:
        return "–"
    return "yes" if abs(sim - target) <= sd else "no"


def same_direction(sim_delta, sim_p, paper_delta, paper_p):
    """'yes' when the simulated difference has the paper's sign and the paper's verdict at 0.05."""
    if sim_delta is None or paper_delta is None:
        return "–"
    paper_significant = paper_p is not None and paper_p < 0.05
    sim_significant = sim_p is not None and sim_p < 0.05
    if paper_significant:
        return "yes" if (sim_delta * paper_delta > 0 and sim_significant) else "no"
    return "yes" if not sim_significant else "no (significant here)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ocip", required=True, help="science-report.json of an OCIP study")
    parser.add_argument("--mig", required=True, help="science-report.json of a MIG study")
    args = parser.parse_args()
    ocip = load(args.ocip)
    mig = load(args.mig)
    if ocip.get("study") != "ocip-study" or mig.get("study") != "mig-study":
        sys.exit("participant_calibration: expected the reports of the ocip-study and mig-study "
                 f"protocols, got '{ocip.get('study')}' and '{mig.get('study')}'")
    measures = ["Success rate", "Balance time (s)", "Time to success (s)", "RMS error"]

    print("### Fit (unassisted data)\n")
    print("| data | measure | paper μ (SD) | simulated μ (SD) | within the paper's SD |")
    print("|---|---|---|---|---|")
    assistance = ocip["ocip_assistance"].get("rows", [])
    for m in measures:
        r = row(assistance, m)
        p = r["paper"]
        print(f"| OCIP unassisted column | {m} | {fmt(p.get('mean_a'))} ({fmt(p.get('sd_a'))}) | "
              f"{fmt(r['a']['mean'])} ({fmt(r['a']['sd'])}) | "
              f"{within_sd(r['a']['mean'], p.get('mean_a'), p.get('sd_a'))} |")
    set2 = mig["mig_set2"].get("rows", [])
    for m in measures[1:] + ["Ergodic metric"]:
        r = row(set2, m)
        p = r["paper"]
        note = " (scale differs, see the report)" if m == "Ergodic metric" else ""
        print(f"| MIG control, set 2 (unassisted) | {m}{note} | {fmt(p.get('mean_a'))} "
              f"({fmt(p.get('sd_a'))}) | {fmt(r['a']['mean'])} ({fmt(r['a']['sd'])}) | "
              f"{within_sd(r['a']['mean'], p.get('mean_a'), p.get('sd_a')) if not note else '–'} |")

    print("\n### Held out (never tuned to)\n")
    print("| comparison | measure | paper | simulated | as the paper |")
    print("|---|---|---|---|---|")
    for m in measures + ["Ergodic metric"]:
        r = row(assistance, m)
        p = r["paper"]
        print(f"| OCIP assisted column | {m} | {fmt(p.get('mean_b'))} ({fmt(p.get('sd_b'))}); "
              f"Δ {fmt(p.get('mean_b') - p.get('mean_a') if p.get('mean_b') is not None else None)}"
              f", p = {fmt(p.get('p'))} | {fmt(r['b']['mean'])} ({fmt(r['b']['sd'])}); "
              f"Δ {fmt(r['delta'])}, p = {fmt(r['test']['p'])} | "
              f"{same_direction(r['delta'], r['test']['p'], (p.get('mean_b') or 0) - (p.get('mean_a') or 0), p.get('p'))} |")
    for m in measures[1:] + ["Ergodic metric"]:
        r = row(set2, m)
        p = r["paper"]
        paper_delta = p["mean_b"] - p["mean_a"]
        extra = ""
        if m == "Balance time (s)":
            inside = 0.3 <= r["delta"] <= 2.5
            extra = f"; target Δ 0.3–2.5 s: {'yes' if inside else 'no'}"
        print(f"| MIG set 2, training − control | {m} | {fmt(p['mean_b'])} vs {fmt(p['mean_a'])}; "
              f"Δ {fmt(paper_delta)}, p = {fmt(p.get('p'))} | {fmt(r['b']['mean'])} vs "
              f"{fmt(r['a']['mean'])}; Δ {fmt(r['delta'])}, p = {fmt(r['test']['p'])} | "
              f"{same_direction(r['delta'], r['test']['p'], paper_delta, p.get('p'))}{extra} |")
    for analysis in mig.get("mig_anova") or []:
        block = (analysis.get("effects") or {}).get("block")
        if not block:
            continue
        paper = (analysis.get("paper") or {}).get("block") or {}
        paper_p = paper.get("p") if paper.get("p") is not None else paper.get("p_text")
        print(f"| MIG block effect (sets 1, 3; ANOVA) | {analysis['measure']} | "
              f"F = {fmt(paper.get('F'))}, p = {fmt(paper_p)} | F({block['df1']:.0f}, "
              f"{block['df2']:.0f}) = {fmt(block['F'])}, p = {fmt(block['p'])} | "
              f"{'yes' if block['p'] < 0.05 else 'no'} |")
        interaction = (analysis.get("effects") or {}).get("group_x_block")
        paper_x = (analysis.get("paper") or {}).get("group_x_block") or {}
        if interaction:
            px = paper_x.get("p") if paper_x.get("p") is not None else paper_x.get("p_text")
            paper_significant = (paper_x.get("p") is not None and paper_x["p"] < 0.05)
            sim_significant = interaction["p"] < 0.05
            print(f"| MIG group × block (sets 1, 3; ANOVA) | {analysis['measure']} | "
                  f"F = {fmt(paper_x.get('F'))}, p = {fmt(px)} | F({interaction['df1']:.0f}, "
                  f"{interaction['df2']:.0f}) = {fmt(interaction['F'])}, "
                  f"p = {fmt(interaction['p'])} | "
                  f"{'yes' if paper_significant == sim_significant else 'no'} |")
    retention = ocip.get("ocip_retention", {}).get("rows", [])
    for m in ["RMS error", "Ergodic metric"]:
        r = row(retention, m)
        p = r["paper"]
        paper_delta = p["mean_b"] - p["mean_a"]
        print(f"| OCIP week 2, trained − control | {m} | {fmt(p['mean_b'])} vs {fmt(p['mean_a'])};"
              f" Δ {fmt(paper_delta)}, p = {fmt(p.get('p'))} | {fmt(r['b']['mean'])} vs "
              f"{fmt(r['a']['mean'])}; Δ {fmt(r['delta'])}, p = {fmt(r['test']['p'])} | "
              f"{same_direction(r['delta'], r['test']['p'], paper_delta, p.get('p'))} |")
    for key, title in [("initial_skill", "PRA vs initial skill (OCIP)"),
                       ("current_performance", "PRA vs the trial's performance (OCIP)")]:
        for block in ocip.get(key, []):
            if block.get("criterion") != "ocip":
                continue
            for r in block["rows"]:
                if r.get("paper_r") is None:
                    continue
                sign_ok = (r["r"] < 0) == (r["paper_r"] < 0) and r["p"] < 0.05
                extra = ""
                if key == "current_performance" and r["measure"] == "Balance time (s)":
                    extra = f"; target r ≤ −0.3: {'yes' if r['r'] <= -0.3 else 'no'}"
                print(f"| {title} | {r['measure']} | r = {fmt(r['paper_r'])} | "
                      f"r = {fmt(r['r'])} (p = {fmt(r['p'])}, n = {r['n']}) | "
                      f"{'yes' if sign_ok else 'no'}{extra} |")


if __name__ == "__main__":
    main()
