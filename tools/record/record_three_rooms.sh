#!/usr/bin/env bash
# Makes the committed recording tests/data/recordings/three_rooms.mcap (DESIGN.md §10
# "tests with recorded streams"): the real avs-server and avs-onboard on loopback, the
# simulated robot in tools/sim/worlds/three_rooms.yaml starting at the world's
# robot.start, driven with `avsctl robots goto` along the corridor and into every
# room (office1, the kitchen, office2), recorded by avs-onboard's MCAP recorder.
#
#   tools/record/record_three_rooms.sh [--bin-dir DIR] [--out FILE.mcap] [--keep-work]
#
# DIR defaults to $AVS_BIN_DIR, else build/bin. The robot runs the shipped
# firmware_config/robot.yaml with only the camera streams thinned for a small file
# (the `cameras:` and `perception:` sections appended below); the simulation runs at
# wall-clock speed (time scale 1), so the recording also replays at its true pace
# with `avs-onboard --hardware replay:FILE`. Exit codes: 0 ok, 1 the run failed
# (logs are printed), 2 bad usage.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${AVS_BIN_DIR:-$repo/build/bin}"
out="$repo/tests/data/recordings/three_rooms.mcap"
keep=""
world="$repo/tools/sim/worlds/three_rooms.yaml"

while [ $# -gt 0 ]; do
  case "$1" in
    --bin-dir) [ $# -ge 2 ] || { echo "record_three_rooms: --bin-dir needs a value" >&2; exit 2; }; bin="$2"; shift 2 ;;
    --out) [ $# -ge 2 ] || { echo "record_three_rooms: --out needs a value" >&2; exit 2; }; out="$2"; shift 2 ;;
    --keep-work) keep=1; shift ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "record_three_rooms: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for p in avs-server avs-onboard avsctl; do
  [ -x "$bin/$p" ] || { echo "record_three_rooms: $bin/$p not found (build it, or pass --bin-dir)" >&2; exit 2; }
done
bin="$(cd "$bin" && pwd)"

log() { printf 'record_three_rooms: %s\n' "$*" >&2; }

work="$(mktemp -d)"
SERVER_PID="" ONBOARD_PID=""
cleanup() {
  if [ -n "$ONBOARD_PID" ] && kill -INT "$ONBOARD_PID" 2>/dev/null; then wait "$ONBOARD_PID" 2>/dev/null || true; fi
  if [ -n "$SERVER_PID" ] && kill -TERM "$SERVER_PID" 2>/dev/null; then wait "$SERVER_PID" 2>/dev/null || true; fi
  if [ -n "$keep" ]; then log "work folder kept: $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() {
  log "$*"
  for f in "$work"/server.log "$work"/onboard.log; do [ -f "$f" ] && { echo "--- $f" >&2; tail -30 "$f" >&2; }; done
  exit 1
}

# The robot: the shipped config, camera streams thinned (what is recorded per second of
# driving: 10 laser scans and up to 20 odometry messages as usual, a depth cloud of 40 x 30
# points every 2 s, one appearance descriptor, a 320-px JPEG every 20 s).
{
  cat "$repo/firmware_config/robot.yaml"
  cat <<YAML

# --- appended by tools/record/record_three_rooms.sh: a small recording ---
cameras:
  depth: {rate_hz: 2.0, point_stride_px: 16}
perception:
  models_index: $repo/firmware_config/models/models.yaml
  depth_telemetry_rate_hz: 0.5
  jpeg_rate_hz: 0.05
  jpeg_max_width_px: 320
YAML
} >"$work/robot.yaml"

"$bin/avs-server" --listen 127.0.0.1:0 --port-file "$work/port" >"$work/server.log" 2>&1 &
SERVER_PID=$!
for _ in $(seq 200); do [ -s "$work/port" ] && break; sleep 0.05; done
[ -s "$work/port" ] || fail "avs-server did not start"
addr="127.0.0.1:$(tr -d ' \n' <"$work/port")"
ctl=("$bin/avsctl" --server "$addr")

"$bin/avs-onboard" --config "$work/robot.yaml" --server "$addr" --world "$world" --record-dir "$work/rec" \
  >"$work/onboard.log" 2>&1 &
ONBOARD_PID=$!
up=""
for _ in $(seq 200); do
  "${ctl[@]}" robots list 2>/dev/null | grep -q ' connected' && { up=1; break; }
  sleep 0.1
done
[ -n "$up" ] || fail "the robot did not connect"
sleep 1

# The route, world frame (three_rooms.yaml): along the corridor, into office1 through
# d_office1 (2.5, 6), back, into the kitchen through d_kitchen (7.5, 4), back, east and
# into office2 through d_office2 (12, 5). Each leg is a straight line; a door is crossed
# on its normal. Waypoints go to avsctl in the map frame, which is the robot's odometry
# frame at the start: map = R(-yaw0) (world - start).
read -r sx sy syaw < <(sed -n 's/^robot: *{ *start: *\[\([-0-9.]*\), *\([-0-9.]*\), *\([-0-9.]*\)\].*/\1 \2 \3/p' "$world")
[ -n "${syaw:-}" ] || fail "cannot read robot.start from $world"
route=(
  "2.5 5.0" "2.5 8.0" "2.5 5.0"
  "7.5 5.0" "7.5 2.2" "7.5 5.0"
  "11.2 5.0" "13.8 5.0"
)

robot_pose() {  # x y of pose_odom
  "${ctl[@]}" robots list 2>/dev/null |
    sed -n 's/.*pose_odom=(\([-0-9.]*\) m, \([-0-9.]*\) m.*/\1 \2/p' | head -1
}

# Waits for the end of a leg from (fx, fy) to (gx, gy) (map frame): the robot stands
# still (< 5 mm in 0.5 s) having driven the leg's length to within 0.6 m. Its odometry
# pose is all the server lists; it drifts from the map frame (heading error turns long
# legs), so the distance driven is compared, not the position (the margin covers the
# goal tolerance at both ends of the leg and the odometry's scale error). Fails if the
# robot stands still short of that for 15 s (blocked), or after 120 s. That every leg
# really SUCCEEDED is checked on the recording's /results at the end.
wait_leg() {
  local fx="$1" fy="$2" gx="$3" gy="$4" from="$5" start_s="$SECONDS" prev="" still_since=""
  while [ $((SECONDS - start_s)) -lt 120 ]; do
    sleep 0.5
    local now
    now="$(robot_pose)"
    [ -n "$now" ] || continue
    if [ -n "$prev" ] && awk -v a="$prev" -v b="$now" 'BEGIN { split(a, p); split(b, q);
        exit !((p[1]-q[1])^2 + (p[2]-q[2])^2 < 2.5e-5) }'; then
      if awk -v a="$from" -v b="$now" -v fx="$fx" -v fy="$fy" -v gx="$gx" -v gy="$gy" 'BEGIN {
          split(a, p); split(b, q); driven = sqrt((q[1]-p[1])^2 + (q[2]-p[2])^2);
          leg = sqrt((gx-fx)^2 + (gy-fy)^2); exit !(driven > leg - 0.6 && driven < leg + 0.6) }'; then
        return 0
      fi
      [ -n "$still_since" ] || still_since="$SECONDS"
      [ $((SECONDS - still_since)) -lt 15 ] || fail "the robot stopped at odom ($now) on its way to map ($gx, $gy)"
    else
      still_since=""
    fi
    prev="$now"
  done
  fail "the robot did not reach map ($gx, $gy) within 120 s (odom $(robot_pose))"
}

fx=0 fy=0
for point in "${route[@]}"; do
  read -r wx wy <<<"$point"
  read -r mx my < <(awk -v wx="$wx" -v wy="$wy" -v sx="$sx" -v sy="$sy" -v t="$syaw" \
    'BEGIN { dx = wx - sx; dy = wy - sy; printf "%.3f %.3f\n", cos(t)*dx + sin(t)*dy, -sin(t)*dx + cos(t)*dy }')
  log "goto world ($wx, $wy) = map ($mx, $my)"
  from="$(robot_pose)"
  "${ctl[@]}" --speed 0.5 robots goto avs-robot-1 "$mx" "$my" >/dev/null || fail "avsctl robots goto $mx $my was refused"
  wait_leg "$fx" "$fy" "$mx" "$my" "$from"
  fx="$mx" fy="$my"
done
sleep 1
"${ctl[@]}" robots list >&2
"${ctl[@]}" map get --robot avs-robot-1 >"$work/place_map.txt" 2>&1 || true
head -5 "$work/place_map.txt" >&2

kill -INT "$ONBOARD_PID"
rc=0
wait "$ONBOARD_PID" || rc=$?
ONBOARD_PID=""
[ "$rc" -eq 0 ] || fail "avs-onboard exited with $rc"
grep -h "record" "$work/onboard.log" >&2 || true

shopt -s nullglob
files=("$work"/rec/*.mcap)
[ "${#files[@]}" -eq 1 ] || fail "expected one recording file in $work/rec, found ${#files[@]}"
# Every leg's FollowPath ended SUCCEEDED (CommandResult.outcome 1), read back with the
# independent MCAP reader when node and @mcap/core are installed (tools/avs setup).
if command -v node >/dev/null && [ -d "$repo/tools/node_modules/@mcap/core" ]; then
  node "$repo/onboard/recorder/mcap/mcap_verify.mjs" "${files[0]}" >"$work/dump.tsv" 2>"$work/verify.log" ||
    fail "the recording does not verify: $(cat "$work/verify.log")"
  ok="$(grep -c '^/results.*"outcome":1[,}]' "$work/dump.tsv" || true)"
  [ "$ok" -eq "${#route[@]}" ] || fail "$ok of ${#route[@]} legs SUCCEEDED (see /results in ${files[0]})"
  log "$(cat "$work/verify.log"); all ${#route[@]} legs SUCCEEDED"
fi
mkdir -p "$(dirname "$out")"
cp "${files[0]}" "$out"
log "wrote $out ($(stat -c %s "$out") bytes)"
