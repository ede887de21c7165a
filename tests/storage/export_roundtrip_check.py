#!/usr/bin/env python3
"""Independent check of an HSC Trainer export: reads the CSV files with Python's csv module and
the database with Python's sqlite3 module (none of the program's own code), decodes the device
BLOBs from their documented layout, and compares every exported value with the database.

usage: export_roundtrip_check.py <database> <export directory> <study code> <device: 0|1>
Prints "ROUNDTRIP OK ..." and exits 0, or prints every mismatch and exits 1.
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


def problem(text):
    if len(problems) < 50:
        problems.append(text)


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        raw = f.read()
    if not raw.endswith("\r\n"):
        problem(f"{path}: rows do not end with CRLF")
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f, strict=True)
        rows = list(reader)
    header, body = rows[0], rows[1:]
    for i, row in enumerate(body):
        if len(row) != len(header):
            problem(f"{path}: row {i + 1} has {len(row)} fields, header {len(header)}")
    return header, [dict(zip(header, row)) for row in body]


def same_number(text, value, where):
    if value is None:
        if text != "":
            problem(f"{where}: expected empty, got {text!r}")
        return
    if text == "":
        problem(f"{where}: expected {value!r}, got empty")
        return
    parsed = float(text)
    if not (parsed == value or (math.isnan(parsed) and math.isnan(value))):
        problem(f"{where}: expected {value!r}, got {text!r}")


def same_text(text, value, where):
    expected = "" if value is None else str(value)
    if text != expected:
        problem(f"{where}: expected {expected!r}, got {text!r}")


def decode_device(blob, count, encoding, t0):
    data = zlib.decompress(blob) if encoding == "zlib-f32le" else blob
    if len(data) != count * 7 * 4:
        problem(f"device chunk at t0 {t0}: {len(data)} bytes for {count} samples")
        return []
    floats = struct.unpack(f"<{count * 6}f", data[: count * 6 * 4])
    flags = struct.unpack(f"<{count}I", data[count * 6 * 4:])
    out = []
    for i in range(count):
        col = [floats[c * count + i] for c in range(6)]
        out.append([t0 + col[0]] + col[1:] + [flags[i]])
    return out


def main():
    db_path, out_dir, study_code, device = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
    db = sqlite3.connect(db_path)
    with open(os.path.join(out_dir, "data_dictionary.json"), encoding="utf-8") as f:
        dictionary = json.load(f)
    files = dictionary["files"]
    for name, spec in files.items():
        for column in spec["columns"]:
            if "unit" not in column or "description" not in column:
                problem(f"dictionary {name}: column {column.get('name')} lacks unit or description")

    def check_header(header, key, path):
        names = [c["name"] for c in files[key]["columns"]]
        if header != names:
            problem(f"{path}: header {header} differs from the dictionary's {names}")

    study_id = db.execute("SELECT study_id FROM studies WHERE code = ?", (study_code,)).fetchone()[0]

    header, participants = read_csv(os.path.join(out_dir, "participants.csv"))
    check_header(header, "participants.csv", "participants.csv")
    db_participants = db.execute(
        "SELECT code, participant_id, sex, age_band, handedness, stratum, group_code, consent_version,"
        " consent_at, enrolled_at, withdrawn_at, withdrawal_reason, synthetic_skill FROM participants"
        " WHERE study_id = ? ORDER BY participant_id", (study_id,)).fetchall()
    if len(participants) != len(db_participants):
        problem(f"participants.csv has {len(participants)} rows, database {len(db_participants)}")
    for row, p in zip(participants, db_participants):
        where = f"participants.csv {p[0]}"
        for name, value in zip(["participant", "participant_id", "sex", "age_band", "handedness",
                                "stratum", "group", "consent_version", "consent_at", "enrolled_at",
                                "withdrawn_at", "withdrawal_reason"], p[:12]):
            same_text(row[name], value, f"{where} {name}")
        same_number(row["synthetic_skill"], p[12], f"{where} synthetic_skill")
        same_text(row["study"], study_code, f"{where} study")

    header, sessions = read_csv(os.path.join(out_dir, "sessions.csv"))
    check_header(header, "sessions.csv", "sessions.csv")
    db_sessions = {r[0]: r for r in db.execute(
        "SELECT s.session_id, p.code, s.session_number, s.started_at, s.ended_at, s.status,"
        " s.status_reason, s.operator_name, s.arm_mass_kg, s.k_cart, s.setup_json FROM sessions s"
        " JOIN participants p USING (participant_id) WHERE p.study_id = ?", (study_id,))}
    if len(sessions) != len(db_sessions):
        problem(f"sessions.csv has {len(sessions)} rows, database {len(db_sessions)}")
    for row in sessions:
        s = db_sessions.get(int(row["session_id"]))
        if s is None:
            problem(f"sessions.csv: unknown session {row['session_id']}")
            continue
        where = f"sessions.csv {s[0]}"
        for name, value in zip(["participant", "session", "started_at", "ended_at", "status",
                                "status_reason", "operator"], s[1:8]):
            same_text(row[name], value, f"{where} {name}")
        same_number(row["arm_mass_kg"], s[8], f"{where} arm_mass_kg")
        same_number(row["k_cart"], s[9], f"{where} k_cart")
        same_text(row["setup_json"], s[10], f"{where} setup_json")

    header, trials = read_csv(os.path.join(out_dir, "trials.csv"))
    check_header(header, "trials.csv", "trials.csv")
    metric_columns = ["success", "time_to_success_s", "balance_time_s", "rms_error",
                      "ergodic_metric", "pra", "shadow_pra", "actions", "rejected_actions",
                      "shadow_rejected_actions", "ticks", "tick_period_mean_s",
                      "tick_jitter_p99_s", "tick_jitter_max_s", "overruns",
                      "device_round_trip_p99_s"]
    db_trials = {r[0]: r for r in db.execute(
        "SELECT t.trial_id, p.code, p.group_code, s.session_number, t.session_id, t.set_number,"
        " t.trial_number, t.attempt, t.assistance, t.shadow_criterion, t.status, t.status_reason,"
        " t.started_at, t.ended_at, " + ", ".join("t." + c for c in metric_columns) +
        ", t.samples_dropped, t.device_samples_dropped, t.parameters_json FROM trials t"
        " JOIN sessions s USING (session_id) JOIN participants p USING (participant_id)"
        " WHERE p.study_id = ?", (study_id,))}
    if len(trials) != len(db_trials):
        problem(f"trials.csv has {len(trials)} rows, database {len(db_trials)}")
    total_samples = 0
    total_device = 0
    for row in trials:
        t = db_trials.get(int(row["trial_id"]))
        if t is None:
            problem(f"trials.csv: unknown trial {row['trial_id']}")
            continue
        where = f"trials.csv trial {t[0]}"
        for name, value in zip(["participant", "group", "session", "session_id", "set", "trial",
                                "attempt", "assistance", "shadow_criterion", "status",
                                "status_reason", "started_at", "ended_at"], t[1:14]):
            same_text(row[name], value, f"{where} {name}")
        for i, name in enumerate(metric_columns):
            same_number(row[name], t[14 + i], f"{where} {name}")
        same_text(row["samples_dropped"], t[30], f"{where} samples_dropped")
        same_text(row["device_samples_dropped"], t[31], f"{where} device_samples_dropped")
        same_text(row["parameters_json"], t[32], f"{where} parameters_json")

        samples_path = os.path.join(out_dir, row["samples_file"])
        header, samples = read_csv(samples_path)
        check_header(header, "*_samples.csv", samples_path)
        db_samples = db.execute(
            "SELECT t_s, theta_rad, theta_dot_rad_s, x_c_m, x_c_dot_m_s, u_user_m_s2, u_c_m_s2,"
            " u_applied_m_s2, accepted, criterion_value, shadow_accepted, shadow_value,"
            " handle_force_n FROM samples WHERE trial_id = ? ORDER BY seq", (t[0],)).fetchall()
        same_text(row["n_samples"], len(db_samples), f"{where} n_samples")
        if len(samples) != len(db_samples):
            problem(f"{samples_path}: {len(samples)} rows, database {len(db_samples)}")
        for i, (s, d) in enumerate(zip(samples, db_samples)):
            for name, value in zip(header, d):
                if name in ("accepted", "shadow_accepted"):
                    same_text(s[name], value, f"{samples_path} row {i} {name}")
                else:
                    same_number(s[name], value, f"{samples_path} row {i} {name}")
        total_samples += len(samples)

        if device:
            device_path = os.path.join(out_dir, row["device_file"])
            header, device_rows = read_csv(device_path)
            check_header(header, "*_device.csv", device_path)
            expected = []
            for t0, count, encoding, blob in db.execute(
                    "SELECT t0_s, count, encoding, data FROM device_samples WHERE trial_id = ?"
                    " ORDER BY chunk", (t[0],)):
                expected += decode_device(blob, count, encoding, t0)
            if len(device_rows) != len(expected):
                problem(f"{device_path}: {len(device_rows)} rows, database {len(expected)}")
            for i, (r, e) in enumerate(zip(device_rows, expected)):
                for name, value in zip(header, e):
                    if name == "flags":
                        same_text(r[name], value, f"{device_path} row {i} flags")
                    else:
                        same_number(r[name], value, f"{device_path} row {i} {name}")
            total_device += len(device_rows)
        elif row["device_file"] != "":
            problem(f"{where}: device_file {row['device_file']!r} without --device-samples")

    if problems:
        for p in problems:
            print("MISMATCH", p)
        return 1
    print(f"ROUNDTRIP OK participants={len(participants)} sessions={len(sessions)} "
          f"trials={len(trials)} samples={total_samples} device={total_device}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
