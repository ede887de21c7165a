#!/usr/bin/env python3
"""Independent check of an HSC Trainer BIDS export: reads the dataset with Python's csv and json
modules and the database with Python's sqlite3 module (none of the program's own code), decodes
the device BLOBs from their documented layout (storage/README.md), and compares what the dataset
says with what the database holds: the participants, the sessions, and for a sample of trial
attempts (every one with --every 1) the scans row, every motion sample, the channel list, the
sampling frequency, the parameters and the events.

usage: bids_roundtrip_check.py <database> <bids directory> <study code> <device: 0|1> [--every N]
Prints "BIDS ROUNDTRIP OK ..." and exits 0, or prints every mismatch and exits 1.
"""
import csv
import json
import math
import os
import sqlite3
import struct
import sys
import zlib

problems = []

# The filter sample's and the device sample's stored columns, in the database's order.
SAMPLE_COLUMNS = ["t_s", "theta_rad", "theta_dot_rad_s", "x_c_m", "x_c_dot_m_s", "u_user_m_s2",
                  "u_c_m_s2", "u_applied_m_s2", "accepted", "criterion_value", "shadow_accepted",
                  "shadow_value", "handle_force_n"]
DEVICE_COLUMNS = ["t_s", "position_m", "velocity_m_s", "acceleration_m_s2", "force_n",
                  "u_user_m_s2", "flags"]
# The trial's columns in scans.tsv (the database's names; set and trial as the export names them).
TRIAL_TEXT = {"assistance": "assistance", "shadow_criterion": "shadow_criterion",
              "status": "status", "status_reason": "status_reason", "ended_at": "ended_at"}
TRIAL_NUMBERS = ["trial_id", "session_id", "attempt", "success", "time_to_success_s",
                 "balance_time_s", "rms_error", "ergodic_metric", "pra", "shadow_pra", "actions",
                 "rejected_actions", "shadow_rejected_actions", "ticks", "tick_period_mean_s",
                 "tick_jitter_p99_s", "tick_jitter_max_s", "overruns", "device_round_trip_p99_s",
                 "samples_dropped", "device_samples_dropped"]


def problem(text):
    if len(problems) < 50:
        problems.append(text)


def read_tsv(path, header=True):
    with open(path, newline="", encoding="utf-8") as f:
        raw = f.read()
    if "\r" in raw:
        problem(f"{path}: a CR; BIDS TSV here ends lines with LF")
    rows = list(csv.reader(raw.splitlines(), delimiter="\t", quoting=csv.QUOTE_NONE))
    if not header:
        return rows
    head, body = rows[0], rows[1:]
    for i, row in enumerate(body):
        if len(row) != len(head):
            problem(f"{path}: row {i + 1} has {len(row)} cells, header {len(head)}")
    return head, [dict(zip(head, row)) for row in body]


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def tsv_text(value):
    """What the export writes for a text: n/a when empty, tabs and line ends as spaces."""
    if value is None or value == "":
        return "n/a"
    return str(value).replace("\t", " ").replace("\r", " ").replace("\n", " ")


def same_number(text, value, where):
    if value is None:
        if text != "n/a":
            problem(f"{where}: expected n/a, got {text!r}")
        return
    if text == "n/a":
        problem(f"{where}: expected {value!r}, got n/a")
        return
    parsed = float(text)
    if not (parsed == value or (math.isnan(parsed) and math.isnan(value))):
        problem(f"{where}: expected {value!r}, got {text!r}")


def same_text(text, value, where):
    if text != tsv_text(value):
        problem(f"{where}: expected {tsv_text(value)!r}, got {text!r}")


def decode_device(blob, count, encoding, t0):
    data = zlib.decompress(blob) if encoding == "zlib-f32le" else blob
    floats = struct.unpack(f"<{count * 6}f", data[: count * 6 * 4])
    flags = struct.unpack(f"<{count}I", data[count * 6 * 4:])
    return [[t0 + floats[i]] + [floats[c * count + i] for c in range(1, 6)] + [flags[i]]
            for i in range(count)]


def rejection_runs(samples, period, column):
    """(onset, duration) of each run of consecutive samples whose `column` is 0, the onset
    counted from the first sample."""
    index = SAMPLE_COLUMNS.index(column)
    runs, i = [], 0
    while i < len(samples):
        if samples[i][index] != 0:
            i += 1
            continue
        end = i
        while end < len(samples) and samples[end][index] == 0:
            end += 1
        runs.append((samples[i][0] - samples[0][0], (end - i) * period))
        i = end
    return runs


def check_run(db, root, session_dir, row, trial, device, counts):
    """One scans row (a motion file) against its trial in the database."""
    where = f"{session_dir} {row['filename']}"
    columns = [d[0] for d in db.execute("SELECT * FROM trials LIMIT 0").description]
    t = dict(zip(columns, trial))
    same_text(row["acq_time"], t["started_at"], f"{where} acq_time")
    same_text(row["set"], t["set_number"], f"{where} set")
    same_text(row["trial"], t["trial_number"], f"{where} trial")
    for name, column in TRIAL_TEXT.items():
        same_text(row[name], t[column], f"{where} {name}")
    for name in TRIAL_NUMBERS:
        same_number(row[name], t[name], f"{where} {name}")

    motion_path = os.path.join(root, session_dir, row["filename"])
    stem = motion_path[: -len("_motion.tsv")]
    system = row["tracksys"]
    if f"_tracksys-{system}_run-" not in stem:
        problem(f"{where}: tracksys {system} but file {row['filename']}")
    head, channels = read_tsv(stem + "_channels.tsv")
    names = [c["name"] for c in channels]
    expected_names = SAMPLE_COLUMNS if system == "filter" else DEVICE_COLUMNS
    if names != expected_names:
        problem(f"{stem}_channels.tsv: channels {names}, expected {expected_names}")
    for c in channels:
        for key in ("component", "type", "tracked_point", "units"):
            if c.get(key, "") == "":
                problem(f"{stem}_channels.tsv: {c['name']} has no {key}")
    sidecar = read_json(stem + "_motion.json")
    if sidecar.get("TaskName") != "cartpendulum":
        problem(f"{stem}_motion.json: TaskName {sidecar.get('TaskName')!r}")
    if sidecar.get("MotionChannelCount") != len(channels):
        problem(f"{stem}_motion.json: MotionChannelCount {sidecar.get('MotionChannelCount')}")
    stored_parameters = json.loads(t["parameters_json"])
    parameters = sidecar["SoftwareFilters"]["HybridSharedControl"]["Parameters"]
    if parameters != stored_parameters:
        problem(f"{stem}_motion.json: parameters differ from the database's")
    if sidecar["SoftwareFilters"]["HybridSharedControl"]["Assistance"] != t["assistance"]:
        problem(f"{stem}_motion.json: assistance differs")
    rows = read_tsv(motion_path, header=False)

    if system == "filter":
        samples = db.execute("SELECT " + ", ".join(SAMPLE_COLUMNS) +
                             " FROM samples WHERE trial_id = ? ORDER BY seq",
                             (t["trial_id"],)).fetchall()
        if len(rows) != len(samples):
            problem(f"{motion_path}: {len(rows)} rows, database {len(samples)}")
        for i, (r, s) in enumerate(zip(rows, samples)):
            for name, text, value in zip(SAMPLE_COLUMNS, r, s):
                same_number(text, value, f"{motion_path} row {i} {name}")
        period = stored_parameters.get("metrics", {}).get("sample_period_s")
        if period is None:
            period = samples[1][0] - samples[0][0]
        if abs(sidecar["SamplingFrequency"] - 1.0 / period) > 1e-9 * sidecar["SamplingFrequency"]:
            problem(f"{stem}_motion.json: SamplingFrequency {sidecar['SamplingFrequency']}, "
                    f"expected {1.0 / period}")
        counts["samples"] += len(rows)

        # The events, from the database's samples and metrics by their documented rules.
        events_path = motion_path.replace("_tracksys-filter", "").replace("_motion.tsv",
                                                                           "_events.tsv")
        head, events = read_tsv(events_path)
        if head != ["onset", "duration", "trial_type"]:
            problem(f"{events_path}: header {head}")
        expected = [(0.0, len(samples) * period, "trial")]
        if t["success"] == 1:
            expected.append((0.0, max(0.0, t["time_to_success_s"] - samples[0][0]), "swing_up"))
        expected += [(o, d, "rejection") for o, d in rejection_runs(samples, period, "accepted")]
        expected += [(o, d, "shadow_rejection")
                     for o, d in rejection_runs(samples, period, "shadow_accepted")]
        expected.sort(key=lambda e: e[0])
        got = [(float(e["onset"]), float(e["duration"]), e["trial_type"]) for e in events]
        if sorted(got) != sorted(expected):
            problem(f"{events_path}: {len(got)} events, expected {len(expected)}; first "
                    f"difference {next((g, e) for g, e in zip(sorted(got), sorted(expected)) if g != e) if len(got) == len(expected) else ''}")
        counts["rejections"] += sum(1 for e in got if e[2] == "rejection")
        counts["runs"] += 1
    else:
        if not device:
            problem(f"{where}: a device file without --device-samples")
        expected = []
        for t0, count, encoding, blob in db.execute(
                "SELECT t0_s, count, encoding, data FROM device_samples WHERE trial_id = ?"
                " ORDER BY chunk", (t["trial_id"],)):
            expected += decode_device(blob, count, encoding, t0)
        if len(rows) != len(expected):
            problem(f"{motion_path}: {len(rows)} rows, database {len(expected)}")
        for i, (r, e) in enumerate(zip(rows, expected)):
            for name, text, value in zip(DEVICE_COLUMNS, r, e):
                same_number(text, value, f"{motion_path} row {i} {name}")
        counts["device"] += len(rows)


def main():
    args = sys.argv[1:]
    every = 1
    if "--every" in args:
        i = args.index("--every")
        every = int(args[i + 1])
        del args[i:i + 2]
    db_path, root, study_code, device = args[0], args[1], args[2], args[3] == "1"
    db = sqlite3.connect(db_path)
    study_id = db.execute("SELECT study_id FROM studies WHERE code = ?",
                          (study_code,)).fetchone()[0]

    description = read_json(os.path.join(root, "dataset_description.json"))
    if description.get("BIDSVersion") != "1.9.0" or description.get("DatasetType") != "raw":
        problem(f"dataset_description.json: {description}")

    head, participants = read_tsv(os.path.join(root, "participants.tsv"))
    described = read_json(os.path.join(root, "participants.json"))
    for column in head:
        if column not in described:
            problem(f"participants.json does not describe {column}")
    db_participants = db.execute(
        "SELECT participant_id, code, group_code, sex, age_band, handedness, synthetic_skill"
        " FROM participants WHERE study_id = ? ORDER BY participant_id", (study_id,)).fetchall()
    if len(participants) != len(db_participants):
        problem(f"participants.tsv has {len(participants)} rows, database {len(db_participants)}")

    counts = {"samples": 0, "device": 0, "runs": 0, "rejections": 0, "checked": 0, "files": 0}
    seen = 0
    for row, p in zip(participants, db_participants):
        pid, code = p[0], p[1]
        label = "".join(c for c in code if c.isalnum())
        sub = "sub-" + label
        same_text(row["participant_id"], sub, f"participants.tsv {code} participant_id")
        for name, value in zip(["participant", "group", "sex", "age_band", "handedness"], p[1:6]):
            same_text(row[name], value, f"participants.tsv {code} {name}")
        same_number(row["synthetic_skill"], p[6], f"participants.tsv {code} synthetic_skill")

        db_sessions = db.execute(
            "SELECT session_id, session_number, started_at, status FROM sessions"
            " WHERE participant_id = ? ORDER BY session_number, started_at, session_id",
            (pid,)).fetchall()
        if not db_sessions:
            continue
        head, sessions = read_tsv(os.path.join(root, sub, sub + "_sessions.tsv"))
        numbers = sorted({s[1] for s in db_sessions})
        if [r["session_id"] for r in sessions] != [f"ses-{n}" for n in numbers]:
            problem(f"{sub}_sessions.tsv: sessions {[r['session_id'] for r in sessions]}, "
                    f"database numbers {numbers}")
        for r in sessions:
            tries = [s for s in db_sessions if f"ses-{s[1]}" == r["session_id"]]
            same_text(r["tries"], len(tries), f"{sub} {r['session_id']} tries")
            same_text(r["acq_time"], tries[0][2], f"{sub} {r['session_id']} acq_time")
            same_text(r["status"], tries[-1][3], f"{sub} {r['session_id']} status")

        for n in numbers:
            ses = f"ses-{n}"
            session_dir = os.path.join(sub, ses)
            ids = [s[0] for s in db_sessions if s[1] == n]
            trials = db.execute(
                "SELECT * FROM trials WHERE session_id IN (" + ",".join("?" * len(ids)) + ")",
                ids).fetchall()
            columns = [d[0] for d in db.execute("SELECT * FROM trials LIMIT 0").description]
            by_id = {dict(zip(columns, t))["trial_id"]: t for t in trials}
            with_samples = {i for (i,) in db.execute(
                "SELECT DISTINCT trial_id FROM samples WHERE trial_id IN (" +
                ",".join("?" * len(by_id)) + ")", list(by_id))} if by_id else set()
            scans_path = os.path.join(root, session_dir, f"{sub}_{ses}_scans.tsv")
            if not with_samples:
                if os.path.exists(scans_path):
                    problem(f"{scans_path}: a session without samples has a scans file")
                continue
            head, scans = read_tsv(scans_path)
            scans_json = read_json(scans_path[:-4] + ".json")
            for column in head:
                if column not in scans_json:
                    problem(f"{scans_path[:-4]}.json does not describe {column}")
            filter_rows = [r for r in scans if r["tracksys"] == "filter"]
            if sorted(int(r["trial_id"]) for r in filter_rows) != sorted(with_samples):
                problem(f"{scans_path}: runs of trials {[r['trial_id'] for r in filter_rows]}, "
                        f"database trials with samples {sorted(with_samples)}")
            device_rows = [r for r in scans if r["tracksys"] == "device"]
            if device and len(device_rows) != len(filter_rows):
                problem(f"{scans_path}: {len(device_rows)} device files, {len(filter_rows)} runs")
            # The sample: every N-th trial attempt of the study, with each of its files.
            chosen = {r["trial_id"] for k, r in enumerate(filter_rows) if (seen + k) % every == 0}
            seen += len(filter_rows)
            for r in scans:
                counts["files"] += 1
                if r["trial_id"] not in chosen:
                    continue
                trial = by_id.get(int(r["trial_id"]))
                if trial is None:
                    problem(f"{scans_path}: unknown trial {r['trial_id']}")
                    continue
                check_run(db, root, session_dir, r, trial, device, counts)
                counts["checked"] += 1

    if problems:
        for p in problems:
            print("MISMATCH", p)
        return 1
    print(f"BIDS ROUNDTRIP OK participants={len(participants)} files={counts['files']} "
          f"checked={counts['checked']} runs={counts['runs']} samples={counts['samples']} "
          f"device={counts['device']} rejections={counts['rejections']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
