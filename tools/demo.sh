#!/usr/bin/env bash
# The main job behind `make demo`.
#   tools/demo.sh BUILD_DIR OUT_DIR
# Runs `hsc demo` when the application is built; until then it runs the most complete
# end-to-end path that exists and says plainly what is not there yet.
set -euo pipefail
build="${1:-build/release}"
out="${2:-out/demo}"

if [[ -x "$build/app/hsc" ]]; then
  exec "$build/app/hsc" demo --out "$out"
fi

cat <<'TEXT'
HSC Trainer demo
================
The operator application `hsc` is not built in this version, so the full demo (two synthetic
participants running the demo protocol against the nact3d-device process over DDS, with
offscreen displays, export, report and videos) cannot run yet.

Running what exists end to end: two processes discovering each other over Fast DDS with the
loopback-only test profile, with their sockets checked to be on 127.0.0.1 only.
TEXT
ctest --test-dir "$build" -R 'DdsTestProfile' --output-on-failure

cat <<'TEXT'

Not available yet:
  core       cart-pendulum dynamics, SAC + LQR, MIG / OCIP criteria, hybrid filter, metrics
  device     1 kHz admittance loop, safety supervisor, simulated arm, nact3d-device over DDS
  storage    SQLite trial store, writer thread, recovery, CSV export
  protocols  MIG and OCIP study files, allocation tables, schedules
  ui         participant display, operator console, replay video, report figures
  app        the `hsc` command line and `hsc demo`
TEXT
