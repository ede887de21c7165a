#!/usr/bin/env python3
"""Checksums of an `hsc export` folder that do not depend on when or in which order it was made.

A behaviour-preserving change of the code must leave both sums as they were for the same
`hsc simulate` command (same protocol, seed, participants and start date). What is left out is
what the wall clock and the order of parallel participants decide: database row ids, the
started/ended stamps, and the set-up's confirmation times and device incarnation.

    tools/export_checksums.py EXPORT_FOLDER
"""
import csv
import hashlib
import io
import json
import pathlib
import sys

CLOCK_COLUMNS = {"trial_id", "session_id", "started_at", "ended_at"}


def trial_metrics_sum(folder):
    with open(folder / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    key = lambda r: (r["participant"], int(r["session"]), int(r["set"]), int(r["trial"]), int(r["attempt"]))
    out = io.StringIO()
    for row in sorted(rows, key=key):
        out.write(json.dumps({k: v for k, v in row.items() if k not in CLOCK_COLUMNS}, sort_keys=True))
        out.write("\n")
    return hashlib.sha256(out.getvalue().encode()).hexdigest(), len(rows)


def samples_sum(folder):
    digest = hashlib.sha256()
    files = sorted(folder.rglob("*_samples.csv"))
    for path in files:
        digest.update(str(path.relative_to(folder)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest(), len(files)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: export_checksums.py EXPORT_FOLDER")
    folder = pathlib.Path(sys.argv[1])
    metrics, n_trials = trial_metrics_sum(folder)
    samples, n_files = samples_sum(folder)
    print(f"trial metrics {metrics[:16]} ({n_trials} trials)")
    print(f"samples       {samples[:16]} ({n_files} files)")


if __name__ == "__main__":
    main()
