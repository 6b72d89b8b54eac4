#!/usr/bin/env bash
# corvus bridge seen by Foxglove's WebSocket protocol client from npm (issue 16;
# tests/npm/bridge_check.mjs: @foxglove/ws-protocol over `ws`, messages decoded by Foxglove's
# ros2idl parser and CDR reader from the schemas the bridge advertises):
#  1. launch_configs/small_body_live.yaml starts the bridge as a node of the graph: during the
#     paced mission, /sim/clock and /policy/request as the client decodes them equal, field for
#     field, a bag recorded of the same run (`corvus bag export`);
#  2. an outage published by a client through that bridge (clientPublish, /ground/outage) is
#     applied by the launch's ground: the bag's /ground/schedule lists it, and the mission summary
#     lists it and flies window 1 with the stations `corvus eval --outage` gives it;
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

wait_for_url() {  # wait_for_url LOG PID: sets $url from the bridge's "serving ... on ws://..." line
  url=""
  for _ in $(seq 1 100); do
    kill -0 "$2" 2> /dev/null || break
    url="$(grep -Eo 'ws://127\.0\.0\.1:[0-9]+' "$1" || true)"
    [ -n "$url" ] && break
    sleep 0.1
  done
  [ -n "$url" ] || fail "the bridge did not start: $(cat "$1")"
}

# 1. and 2. The live launch, its bridge on a free port, the sim held 3 s (the file's start_delay)
# so the clients are in before step 0; an outage of Madrid over the first downlink window (76,400-86,400 s) from a client.
"$corvus" launch "$src/launch_configs/small_body_live.yaml" --pace 20000 \
  --set nodes.bridge.parameters.port=0 \
  --record "$dir/bag" --summary "$dir/summary.json" > "$dir/launch.log" 2>&1 &
launch=$!
pids+=("$launch")
wait_for_url "$dir/launch.log" "$launch"
grep -q "^\[bridge\] corvus bridge: serving the graph on $url" "$dir/launch.log" ||
  fail "the bridge is not the launch's node: $(cat "$dir/launch.log")"
"$node" "$check" subscribe "$url" --count 100000 --timeout 120 \
  --csv /sim/clock "$dir/clock.csv" --csv /policy/request "$dir/request.csv" \
  > "$dir/live.out" 2>&1 &
client=$!
outage='{"header":{"step":"0","sim_time_ns":"0","source":"foxglove"},"outage_id":77,
 "station":"madrid","start_ns":"76000000000000","end_ns":"90000000000000","cancelled":false,
 "reason":"injected from a Foxglove client"}'
"$node" "$check" publish "$url" /ground/outage "$outage" > "$dir/publish.out" 2>&1 ||
  { cat "$dir/publish.out"; fail "publishing through the bridge"; }
grep -q '"statuses":\[\]' "$dir/publish.out" || fail "status on a good publication: $(cat "$dir/publish.out")"
wait "$launch" || { cat "$dir/launch.log"; fail "the live mission"; }
grep -q "bridge stopped (exit 0)" "$dir/launch.log" || fail "the bridge did not stop cleanly"
"$corvus" bag export "$dir/bag" --topic /sim/clock -o "$dir/clock.csv.tmp" > /dev/null
"$corvus" bag export "$dir/bag" --topic /policy/request -o "$dir/request.csv.tmp" > /dev/null
mv "$dir/clock.csv.tmp" "$dir/clock.csv"
mv "$dir/request.csv.tmp" "$dir/request.csv"
wait "$client" || { cat "$dir/live.out"; fail "the live messages differ from the bag"; }
cat "$dir/live.out"

# 2. The outage from the client: in the ground's schedule, and flown as eval flies it.
"$corvus" bag export "$dir/bag" --topic /ground/schedule -o "$dir/schedule.csv" > /dev/null
"$corvus" eval --scenario small_body --policy "$src/policy/trained/small_body.yaml" --episodes 1 \
  --seed 1000 --outage madrid:76000:14000 --json "$dir/eval.json" > /dev/null
python3 - "$dir/schedule.csv" "$dir/summary.json" "$dir/eval.json" <<'PY' ||
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ids = {v for r in rows for k, v in r.items() if k.startswith("outages.") and k.endswith(".outage_id")}
assert "77" in ids, ("no schedule lists outage 77", sorted(ids))
live, offline = json.load(open(sys.argv[2])), json.load(open(sys.argv[3]))
assert live["outages"] == offline["outages"], (live["outages"], offline["outages"])
w_live = live["episodes"][0]["downlink_windows"][0]
w_eval = offline["episodes"][0]["downlink_windows"][0]
assert w_live["stations"] == w_eval["stations"] == ["goldstone"], (w_live["stations"], w_eval["stations"])
print("clientPublish: outage 77 from the Foxglove client is in the ground's schedule and the summary:",
      live["outages"], "window 1 stations", w_live["stations"])
PY
  fail "the outage published through the bridge was not flown"

# 3. A bridge started alone beside a small_body ground (no sim: the schedule stays put).
start_bridge() {  # start_bridge LOG [options]: sets $url
  local log="$1"; shift
  "$corvus" bridge --port 0 "$@" > "$log" 2>&1 &
  pids+=("$!")
  wait_for_url "$log" "$!"
}
start_bridge "$dir/bridge2.log" --publish /ground/outage
"$(dirname "$corvus")/corvus-ground" --name ground --param scenario=small_body > "$dir/ground.log" 2>&1 &
pids+=("$!")
revision=""
for _ in $(seq 1 50); do
  "$corvus" topic echo /ground/schedule --once > "$dir/schedule.txt" 2>&1 || true
  revision="$(grep -Eo '^revision: [0-9]+' "$dir/schedule.txt" || true)"
  [ -n "$revision" ] && break
  sleep 0.2
done
[ -n "$revision" ] || fail "no schedule from the ground: $(cat "$dir/schedule.txt" "$dir/ground.log")"

# Bad client messages: one error status each, and the schedule unchanged.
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
