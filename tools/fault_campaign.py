#!/usr/bin/env python3
"""Fault-injection campaign against a built station: SIGKILLs of `hsc` and of `nact3d-device`,
and real-time sessions under CPU load. Counts what a clinic must never see: duplicated trials,
a session `complete` without its trials, a dead `hsc` after a device kill, an integrity failure,
a watchdog abort without a fault injected.

    tools/fault_campaign.py --build build/release --out /tmp/campaign [--hsc-kills 24]
        [--device-kills 24] [--load-sessions 1] [--load 4] [--parts hsc,device,load]

Everything runs on loopback with the UDP test profile (assets/dds/test-udp-loopback.xml) in DDS
domains 60, 70 and 80 (below the 100-232 that tests lease), except the device-kill part, which
uses the shipped default profile (the one a station runs with). Run it alone: its real-time
part measures the machine. Only processes this script started are signalled, by pid. Prints
one JSON object of counts at the end (and writes it to OUT/summary.json).
"""

import argparse
import json
import os
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEMO = os.path.join(ROOT, "assets", "protocols", "demo.json")
TEST_PROFILE = os.path.join(ROOT, "assets", "dds", "test-udp-loopback.xml")
DEFAULT_PROFILE = os.path.join(ROOT, "assets", "dds", "default-loopback.xml")


class Station:
    """A fresh station database with the demo study and `count` enrolled participants."""

    def __init__(self, hsc, folder, count, protocol=DEMO):
        self.hsc = hsc
        self.db = os.path.join(folder, "hsc.db")
        table = os.path.join(folder, "table.csv")
        os.makedirs(folder, exist_ok=True)
        run([hsc, "init", "--db", self.db])
        size = count + (count % 2)
        run([hsc, "allocation", "generate", "--protocol", protocol, "--seed", "3", "--size",
             str(size), "--block-sizes", "2", "--out", table])
        run([hsc, "study", "create", "--db", self.db, "--protocol", protocol, "--allocation",
             table])
        self.codes = []
        for i in range(count):
            code = "P%02d" % (i + 1)
            run([hsc, "enroll", "--db", self.db, "--code", code, "--sex", "F", "--age", "30",
                 "--handedness", "right", "--consent-version", consent_of(protocol)])
            self.codes.append(code)


def consent_of(protocol):
    with open(protocol) as f:
        return json.load(f)["consent_form_version"]


def run(argv, timeout=120):
    done = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=timeout)
    if done.returncode != 0:
        raise RuntimeError("%s: exit %d\n%s" % (" ".join(argv), done.returncode, done.stdout))
    return done.stdout


def start(argv, log):
    return subprocess.Popen(argv, stdout=open(log, "w"), stderr=subprocess.STDOUT)


def wait_line(log, text, timeout):
    until = time.time() + timeout
    while time.time() < until:
        with open(log, errors="replace") as f:
            if text in f.read():
                return True
        time.sleep(0.02)
    return False


def stop(proc, grace=3.0):
    if proc.poll() is not None:
        return proc.returncode
    proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(grace)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


def trials(db):
    con = sqlite3.connect("file:%s?mode=ro" % db, uri=True, timeout=10)
    try:
        rows = con.execute(
            "SELECT p.code, s.session_number, t.set_number, t.trial_number, t.attempt, t.status "
            "FROM trials t JOIN sessions s ON s.session_id = t.session_id "
            "JOIN participants p ON p.participant_id = s.participant_id").fetchall()
        sessions = con.execute(
            "SELECT p.code, s.session_number, s.status FROM sessions s "
            "JOIN participants p ON p.participant_id = s.participant_id").fetchall()
        check = con.execute("PRAGMA integrity_check").fetchone()[0]
    finally:
        con.close()
    return rows, sessions, check


def audit(db, trials_per_session=9):
    """Duplicated complete trials, complete sessions short of trials, integrity."""
    rows, sessions, check = trials(db)
    complete = {}
    for code, number, set_number, trial, _attempt, status in rows:
        if status == "complete":
            key = (code, number, set_number, trial)
            complete[key] = complete.get(key, 0) + 1
    duplicates = sum(n - 1 for n in complete.values() if n > 1)
    per_session = {}
    for (code, number, _s, _t), n in complete.items():
        per_session[(code, number)] = per_session.get((code, number), 0) + 1
    hollow = sum(1 for code, number, status in sessions
                 if status == "complete" and per_session.get((code, number), 0) < trials_per_session)
    finished = {(code, number) for code, number, status in sessions if status == "complete"}
    started = {(code, number) for code, number, _status in sessions}
    return {"duplicated_trials": duplicates, "complete_sessions_missing_trials": hollow,
            "integrity": check, "complete_trials": sum(complete.values()),
            "sessions_not_completed": len(started - finished)}


def session_args(hsc, db, code, command, domain, profile=TEST_PROFILE, clock="lockstep"):
    return [hsc, "session", command, "--db", db, "--code", code, "--device", "dds", "--domain",
            str(domain), "--profile", profile, "--clock", clock, "--display", "none",
            "--auto-start", "--confirm-enable", "--participant-model",
            "synthetic:skill=0.5,seed=9", "--liveliness-lease-ms", "500"]


def device_args(device, domain, profile=TEST_PROFILE, mode="lockstep"):
    return [device, "--domain", str(domain), "--mode", mode, "--participant", "none", "--profile",
            profile, "--liveliness-lease-ms", "500", "--command-deadline-ms", "500",
            "--lockstep-wall-lease-ms", "1000"]


def wait_stopped(pid, timeout=5.0):
    """Waits until every thread of pid is stopped (state T in /proc), so what is read next is
    what the process had written; False when it is gone."""
    until = time.time() + timeout
    while time.time() < until:
        try:
            states = []
            for tid in os.listdir("/proc/%d/task" % pid):
                with open("/proc/%d/task/%s/stat" % (pid, tid)) as f:
                    states.append(f.read().rsplit(") ", 1)[1][0])
        except (FileNotFoundError, ProcessLookupError, IndexError):
            return False
        if all(state in "Tt" for state in states):
            return True
        time.sleep(0.0005)
    return False


def sigstop_until(proc, db, predicate, timeout):
    """Freezes proc whenever the database shows `predicate`; True if caught frozen."""
    until = time.time() + timeout
    while time.time() < until and proc.poll() is None:
        proc.send_signal(signal.SIGSTOP)
        if not wait_stopped(proc.pid):
            continue
        try:
            rows, sessions, _ = trials(db)
        except sqlite3.Error:
            rows, sessions = [], []
        if predicate(rows, sessions):
            return True
        proc.send_signal(signal.SIGCONT)
        time.sleep(0.003)
    return False


def hsc_kills(args, out):
    """SIGKILL hsc at chosen moments, then resume until the session is complete."""
    folder = os.path.join(out, "hsc-kills")
    shutil.rmtree(folder, ignore_errors=True)
    station = Station(args.hsc, folder, args.hsc_kills)
    domain = 60
    device_log = os.path.join(folder, "device.log")
    device = start(device_args(args.device, domain), device_log)
    assert wait_line(device_log, "ready", 30)
    moments = ["in-trial", "trial-end", "between-trials", "set-up", "after-last-trial"]
    results = {m: {"kills": 0, "landed": 0} for m in moments}
    resumes = {"runs": 0, "exit_codes": {}}
    rng = random.Random(args.seed)
    for i, code in enumerate(station.codes):
        moment = moments[i % len(moments)]
        log = os.path.join(folder, "%s-run.log" % code)
        proc = start(session_args(args.hsc, station.db, code, "run", domain), log)
        landed = False
        if moment == "set-up":
            landed = wait_line(log, "session 1 of", 20)
            time.sleep(rng.uniform(0.0, 0.3))
        elif moment == "in-trial":
            landed = sigstop_until(proc, station.db, lambda r, s: any(
                t[5] == "running" for t in r if t[0] == code), 60)
        elif moment == "trial-end":
            target = rng.randint(1, 8)
            landed = sigstop_until(proc, station.db, lambda r, s: sum(
                1 for t in r if t[0] == code and t[5] == "complete") == target, 90)
        elif moment == "between-trials":
            landed = wait_line(log, "set 2 trial 1 attempt 1: running", 60)
            time.sleep(rng.uniform(0.0, 0.5))
        else:  # every trial stored, the session not ended yet
            landed = sigstop_until(proc, station.db, lambda r, s: sum(
                1 for t in r if t[0] == code and t[5] == "complete") == 9 and any(
                    x[0] == code and x[2] == "running" for x in s), 120)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        results[moment]["kills"] += 1
        results[moment]["landed"] += 1 if landed else 0
        # Resume until done (the device may be in safe hold: it is reset by the runner).
        for attempt in range(4):
            rlog = os.path.join(folder, "%s-resume-%d.log" % (code, attempt))
            done = subprocess.run(session_args(args.hsc, station.db, code, "resume", domain),
                                  stdout=open(rlog, "w"), stderr=subprocess.STDOUT, timeout=300)
            resumes["runs"] += 1
            key = str(done.returncode)
            resumes["exit_codes"][key] = resumes["exit_codes"].get(key, 0) + 1
            if done.returncode != 3:
                break
    stop(device)
    summary = audit(station.db)
    summary.update({"moments": results, "resumes": resumes})
    return summary


def device_kills(args, out):
    """SIGKILL nact3d-device mid-session over the default profile; hsc must survive each."""
    folder = os.path.join(out, "device-kills")
    shutil.rmtree(folder, ignore_errors=True)
    sessions_needed = max(1, (args.device_kills + 5) // 6)
    station = Station(args.hsc, folder, sessions_needed)
    domain = 70
    kills = 0
    hsc_deaths = 0
    hsc_exits = {}
    interprocess = 0
    rng = random.Random(args.seed + 1)
    for code in station.codes:
        if kills >= args.device_kills:
            break
        log = os.path.join(folder, "%s.log" % code)
        hsc = start(session_args(args.hsc, station.db, code, "run", domain, args.default_profile),
                    log)
        while hsc.poll() is None:
            dlog = os.path.join(folder, "device-%d.log" % kills)
            device = start(device_args(args.device, domain, args.default_profile), dlog)
            wait_line(dlog, "ready", 30)
            if kills < args.device_kills and hsc.poll() is None:
                time.sleep(rng.uniform(1.0, 4.0))
                device.send_signal(signal.SIGKILL)
                device.wait()
                kills += 1
                time.sleep(rng.uniform(0.0, 1.0))
                if kills % 6 == 0:
                    break
            else:
                try:
                    hsc.wait(300)
                except subprocess.TimeoutExpired:
                    pass
                stop(device)
        if hsc.poll() is None:
            # Let the session finish with a live device.
            dlog = os.path.join(folder, "device-final-%s.log" % code)
            device = start(device_args(args.device, domain, args.default_profile), dlog)
            try:
                hsc.wait(300)
            except subprocess.TimeoutExpired:
                stop(hsc)
            stop(device)
        code_text = open(log, errors="replace").read()
        interprocess += code_text.count("Interprocess")
        rc = hsc.returncode
        hsc_exits[str(rc)] = hsc_exits.get(str(rc), 0) + 1
        if rc is not None and rc < 0:
            hsc_deaths += 1
    summary = audit(station.db)
    summary.update({"device_kills": kills, "hsc_killed_by_a_signal": hsc_deaths,
                    "hsc_exit_codes": hsc_exits, "interprocess_messages": interprocess})
    return summary


def load_sessions(args, out):
    """Real-time sessions (device and station at 1 kHz / 60 Hz over DDS) next to CPU hogs."""
    folder = os.path.join(out, "load")
    shutil.rmtree(folder, ignore_errors=True)
    protocol = os.path.join(folder, "short.json")
    os.makedirs(folder)
    with open(DEMO) as f:
        p = json.load(f)
    p["id"] = "load-check"
    p["timing"] = {"trial_duration_s": 10.0, "countdown_s": 1.0, "rest_between_trials_s": 1.0,
                   "rest_between_sets_s": 1.0}
    for s in p["sessions"][0]["sets"]:
        s["trials"] = 4
    with open(protocol, "w") as f:
        json.dump(p, f)
    station = Station(args.hsc, folder, args.load_sessions, protocol)
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
            for _ in range(args.load)]
    domain = 80
    watchdog = 0
    aborted = 0
    trials_run = 0
    try:
        for code in station.codes:
            dlog = os.path.join(folder, "device-%s.log" % code)
            device = start([args.device, "--domain", str(domain), "--mode", "realtime",
                            "--participant", "none", "--profile", TEST_PROFILE], dlog)
            wait_line(dlog, "ready", 30)
            log = os.path.join(folder, "%s.log" % code)
            argv = session_args(args.hsc, station.db, code, "run", domain, TEST_PROFILE,
                                "realtime")
            argv[argv.index("--liveliness-lease-ms") + 1] = "100"
            subprocess.run(argv, stdout=open(log, "w"), stderr=subprocess.STDOUT, timeout=900)
            stop(device)
            text = open(log, errors="replace").read()
            watchdog += text.count("watchdog: no valid command")
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    rows, _, check = trials(station.db)
    aborted = sum(1 for r in rows if r[5] == "aborted")
    trials_run = len(rows)
    return {"cpu_hogs": args.load, "trials": trials_run, "aborted": aborted,
            "watchdog_messages": watchdog, "integrity": check,
            "load_average": os.getloadavg()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    parser.add_argument("--out", required=True)
    parser.add_argument("--hsc-kills", type=int, default=24)
    parser.add_argument("--device-kills", type=int, default=24)
    parser.add_argument("--load-sessions", type=int, default=1)
    parser.add_argument("--load", type=int, default=4, help="CPU-bound processes beside")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--parts", default="hsc,device,load")
    parser.add_argument("--default-profile", default=DEFAULT_PROFILE,
                        help="the station's default DDS profile (device-kill part)")
    args = parser.parse_args()
    args.hsc = os.path.join(args.build, "app", "hsc")
    args.device = os.path.join(args.build, "device", "dds", "nact3d-device")
    os.makedirs(args.out, exist_ok=True)
    summary = {}
    parts = args.parts.split(",")
    if "hsc" in parts:
        summary["hsc_kills"] = hsc_kills(args, args.out)
    if "device" in parts:
        summary["device_kills"] = device_kills(args, args.out)
    if "load" in parts:
        summary["load"] = load_sessions(args, args.out)
    text = json.dumps(summary, indent=2)
    print(text)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    main()
