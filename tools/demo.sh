#!/usr/bin/env bash
# The main job behind `make demo`.
#   tools/demo.sh BUILD_DIR OUT_DIR
# Runs `hsc demo`: a fresh output folder with a station database, the demo protocol's
# allocation table, two synthetic participants, both sessions against the real nact3d-device
# process over loopback DDS, the export, the report figures and the videos.
set -euo pipefail
build="${1:-build/release}"
out="${2:-out/demo}"

if [[ ! -x "$build/app/hsc" ]]; then
  echo "demo: $build/app/hsc is not built (run make programs)" >&2
  exit 1
fi
exec "$build/app/hsc" demo --out "$out"
