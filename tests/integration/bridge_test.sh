#!/usr/bin/env bash
# corvus bridge seen by Foxglove's WebSocket protocol client from npm (issue 16;
# tests/npm/bridge_check.mjs: @foxglove/ws-protocol over `ws`, messages decoded by Foxglove's
# ros2idl parser and CDR reader from the schemas the bridge advertises):
#  1. during a paced earth_imaging mission, /sim/clock and /policy/request as the client decodes
#     them equal, field for field, a bag recorded of the same run (`corvus bag export`);
#  2. an outage published by the client through the bridge (clientPublish, /ground/outage) is
#     applied by a small_body ground: its /ground/schedule lists it;
#  3. bad client messages each get an error status and change nothing.
# Usage: bridge_test.sh CORVUS SOURCE_DIR NODE DOMAIN
set -euo pipefail
corvus="$1"
src="$2"
node="$3"
domain="$4"
dir="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2> /dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
  rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export CORVUS_DOMAIN_ID="$domain"
check="$src/tests/npm/bridge_check.mjs"

start_bridge() {  # start_bridge LOG [options]: sets $url
  local log="$1"; shift
  "$corvus" bridge --port 0 "$@" > "$log" 2>&1 &
  pids+=("$!")
  url=""
  for _ in $(seq 1 100); do
    url="$(grep -Eo 'ws://127\.0\.0\.1:[0-9]+' "$log" || true)"
    [ -n "$url" ] && break
    sleep 0.1
  done
  [ -n "$url" ] || fail "the bridge did not start: $(cat "$log")"
}

# 1. A paced mission, live through the bridge and recorded.
start_bridge "$dir/bridge1.log"
"$node" "$check" subscribe "$url" --count 200 --timeout 90 \
  --csv /sim/clock "$dir/clock.csv" --csv /policy/request "$dir/request.csv" \
  > "$dir/live.out" 2>&1 &
client=$!
sleep 1
"$corvus" launch "$src/launch_configs/earth_imaging.yaml" --pace 900 --record "$dir/bag" \
  > "$dir/launch.log" 2>&1 || { cat "$dir/launch.log"; fail "the paced mission"; }
"$corvus" bag export "$dir/bag" --topic /sim/clock -o "$dir/clock.csv.tmp" > /dev/null
"$corvus" bag export "$dir/bag" --topic /policy/request -o "$dir/request.csv.tmp" > /dev/null
mv "$dir/clock.csv.tmp" "$dir/clock.csv"
mv "$dir/request.csv.tmp" "$dir/request.csv"
wait "$client" || { cat "$dir/live.out"; fail "the live messages differ from the bag"; }
cat "$dir/live.out"

# 2. An outage from the client, through the bridge, to a small_body ground.
start_bridge "$dir/bridge2.log" --publish /ground/outage
"$(dirname "$corvus")/corvus-ground" --name ground --param scenario=small_body > "$dir/ground.log" 2>&1 &
pids+=("$!")
sleep 2
outage='{"header":{"step":"0","sim_time_ns":"0","source":"foxglove"},"outage_id":77,
 "station":"madrid","start_ns":"3600000000000","end_ns":"13600000000000","cancelled":false,
 "reason":"injected from a Foxglove client"}'
"$node" "$check" publish "$url" /ground/outage "$outage" > "$dir/publish.out" 2>&1 ||
  { cat "$dir/publish.out"; fail "publishing through the bridge"; }
grep -q '"statuses":\[\]' "$dir/publish.out" || fail "status on a good publication: $(cat "$dir/publish.out")"
applied=""
for _ in $(seq 1 50); do
  "$corvus" topic echo /ground/schedule --once > "$dir/schedule.txt" 2>&1 || true
  if grep -q "outage_id: 77" "$dir/schedule.txt"; then applied=yes; break; fi
  sleep 0.2
done
[ -n "$applied" ] || fail "the ground did not apply the outage: $(cat "$dir/schedule.txt" "$dir/ground.log")"
echo "clientPublish: outage 77 from the Foxglove client is in the ground's schedule"

# 3. Bad client messages: one error status each, and the schedule unchanged.
revision="$(grep -Eo '^revision: [0-9]+' "$dir/schedule.txt")"
"$node" "$check" bad "$url" > "$dir/bad.out" 2>&1 || { cat "$dir/bad.out"; fail "bad messages"; }
python3 - "$dir/bad.out" <<'PY' || fail "bad messages: $(cat "$dir/bad.out")"
import json, sys
out = json.loads(open(sys.argv[1]).read())
expected = {
    "not JSON": "not a JSON object",
    "unknown op": "op 'launchTheRocket' is not supported",
    "no such channel": "subscribe: no channel 999",
    "publish to a topic not allowed": "clients may not publish to /fsw/config",
    "wrong schema": "takes encoding cdr",
    "data on a channel not advertised": "client channel 9 was not advertised",
    "a payload that does not decode": "does not decode",
}
for case in out["cases"]:
    want = expected[case["case"]]
    got = case["status"]
    assert len(got) == 1 and want in got[0], (case["case"], got)
print("bad messages:", len(out["cases"]), "cases, one error status each")
PY
cat "$dir/bad.out" | python3 -c "import json,sys; [print('  ', c['case'], '->', c['status'][0]) for c in json.load(sys.stdin)['cases']]"
sleep 0.5
"$corvus" topic echo /ground/schedule --once > "$dir/schedule2.txt" 2>&1 || true
[ "$(grep -Eo '^revision: [0-9]+' "$dir/schedule2.txt")" = "$revision" ] ||
  fail "a bad message changed the schedule: $(cat "$dir/schedule2.txt")"
echo "the schedule is unchanged ($revision)"
