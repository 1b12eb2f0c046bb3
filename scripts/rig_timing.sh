#!/usr/bin/env bash
# Loop timing of `hfm rig run` against `hfm rig virtual` on this machine:
# open loop at a small torque for DURATION s at each rate, RUNS times (--baud
# 1000000: a pty ignores it, and 115200 baud carries at most 393 Hz).
# usage: scripts/rig_timing.sh [HFM_BINARY] [DURATION_S] [RUNS]
set -euo pipefail
hfm="${1:-target/release/hfm}"
duration="${2:-10}"
runs="${3:-3}"
tmp="$(mktemp -d)"
vpid=""
trap '[ -n "$vpid" ] && kill "$vpid" 2> /dev/null; rm -rf "$tmp"' EXIT
for rate in 250 1000; do
  for run in $(seq "$runs"); do
    port=$((51100 + run))
    "$hfm" rig virtual --duration $((duration + 5)) --mocap "udp://127.0.0.1:$port" \
      > "$tmp/virtual.out" 2> /dev/null &
    vpid=$!
    for _ in $(seq 50); do grep -q serial "$tmp/virtual.out" && break; sleep 0.05; done
    serial="$(sed -n 's/^serial: //p' "$tmp/virtual.out")"
    "$hfm" rig run --serial "$serial" --mocap "udp://127.0.0.1:$port" --open-loop \
      --torque 0.005 --duration "$duration" --rate "$rate" --baud 1000000 --log "$tmp/log.csv" --overwrite --json \
      2> "$tmp/run.err" > "$tmp/run.json" || { echo "$rate Hz run $run failed:"; tail -1 "$tmp/run.err"; }
    [ -s "$tmp/run.json" ] && python3 - "$rate" "$run" "$tmp/run.json" <<'PY'
import json, sys
rate, run, path = sys.argv[1:]
d = json.load(open(path)); t = d["timing"]
print(f"{rate:>5} Hz run {run}: {d['ticks']} ticks, missed {t['missed']} "
      f"({100 * t['missed_fraction']:.2f} %), lateness mean {t['mean_late_us']:.1f} us, "
      f"p50 <= {t['p50_late_us']} us, p99 <= {t['p99_late_us']} us, max {t['max_late_us']} us")
PY
    kill "$vpid" 2> /dev/null || true
    wait "$vpid" 2> /dev/null || true
  done
done
