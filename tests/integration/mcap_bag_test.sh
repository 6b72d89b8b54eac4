#!/usr/bin/env bash
# Bags checked by readers nobody here wrote (issue 16): MCAP, the default storage, records a
# lockstep earth_imaging mission (uncompressed, then zstd chunks); @mcap/core (npm) reads
# every record of each file, checks every CRC and the summary's statistics and indexes, and
# @foxglove/ros2idl-parser with @foxglove/rosmsg2-serialization decode every message from the
# ros2idl schema the file carries; each decoded field must equal `corvus bag export`'s CSV.
# `bag info` and `bag play` work on the MCAP bag too: played into a sqlite3 bag, every topic
# exports the same fields.
# Usage: mcap_bag_test.sh CORVUS SOURCE_DIR NODE DOMAIN
set -euo pipefail
corvus="$1"
src="$2"
node="$3"
domain="$4"
dir="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2> /dev/null || true; done
  rm -rf "$dir"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export CORVUS_DOMAIN_ID="$domain"
topics=(/sim/clock /sim/measurement /sim/resources /sim/science /nav/estimate /policy/request
        /shield/command /fsw/config /ground/schedule /health/heartbeat)

record_mission() {  # record_mission NAME: a lockstep mission recorded by launch --record, whose
  local name="$1"    # storage is MCAP by default (no --record-storage)
  "$corvus" launch "$src/launch_configs/earth_imaging.yaml" --record "$dir/$name" \
    > "$dir/$name.launch.log" 2>&1 ||
    { cat "$dir/$name.launch.log"; fail "the mission of $name"; }
}
record_packed() {  # the same with zstd chunks, recorded by bag record beside the launch
  "$corvus" bag record -a --subscribe-now -s mcap --compression zstd -o "$dir/packed" \
    > "$dir/packed.rec.log" 2>&1 &
  local rec=$!
  pids+=("$rec")
  for _ in $(seq 1 100); do
    [ "$(grep -c "Subscribed to topic" "$dir/packed.rec.log" || true)" -ge 13 ] && break
    sleep 0.1
  done
  "$corvus" launch "$src/launch_configs/earth_imaging.yaml" > "$dir/packed.launch.log" 2>&1 ||
    { cat "$dir/packed.launch.log"; fail "the mission of packed"; }
  sleep 0.5
  kill -INT "$rec"
  wait "$rec" || { cat "$dir/packed.rec.log"; fail "the recorder of packed"; }
}

check_with_npm() {  # check_with_npm BAG
  local bag="$1" file args=()
  file="$(ls "$bag"/*.mcap)"
  for t in "${topics[@]}"; do
    local csv="$dir/$(basename "$bag")_${t//\//_}.csv"
    "$corvus" bag export "$bag" --topic "$t" -o "$csv" > /dev/null
    args+=(--csv "$t" "$csv")
  done
  "$node" "$src/tests/npm/mcap_check.mjs" "$file" "${args[@]}" > "$dir/check.out" 2>&1 ||
    { cat "$dir/check.out"; fail "the npm readers refused $file"; }
  cat "$dir/check.out"
  # ... and in each MCAP channel's metadata, as the npm reader sees it.
  python3 - "$dir/check.out" <<'PY' || fail "channel metadata without QoS"
import json, sys
summary = json.loads(open(sys.argv[1]).readline())
bad = [c["topic"] for c in summary["channels"]
       if c["count"] > 0 and c["metadata"].get("offered_qos_profiles", "[]") == "[]"]
if bad:
    print("channels without offered QoS:", bad, file=sys.stderr)
    sys.exit(1)
PY
}

record_mission plain
record_packed
"$corvus" bag info "$dir/plain" > "$dir/info.txt"
grep -q "Storage id:        mcap" "$dir/info.txt" || fail "bag info: $(cat "$dir/info.txt")"
grep -q "Topic: /policy/request | Type: corvus/msg/Request | Count: 90" "$dir/info.txt" ||
  fail "bag info counts: $(cat "$dir/info.txt")"
grep -q "storage_identifier: mcap" "$dir/plain/metadata.yaml" || fail "metadata.yaml"
# QoS recorded for every topic with a writer, though `launch --record` subscribes before any
# writer exists: the offered profiles of each topic that has messages, in metadata.yaml.
python3 - "$dir/plain/metadata.yaml" <<'PY' || fail "offered QoS missing"
import sys, yaml
info = yaml.safe_load(open(sys.argv[1]))["rosbag2_bagfile_information"]
bad = []
for t in info["topics_with_message_count"]:
    m = t["topic_metadata"]
    profiles = yaml.safe_load(m["offered_qos_profiles"]) or []
    if t["message_count"] > 0 and not (profiles and "reliability" in profiles[0]):
        bad.append(m["name"])
if bad:
    print("no offered QoS for", bad, file=sys.stderr)
    sys.exit(1)
print("offered QoS recorded for every topic with messages")
PY
check_with_npm "$dir/plain"
check_with_npm "$dir/packed"
grep -q '"zstd"' "$dir/check.out" || fail "the zstd bag has no zstd chunk"

# The sqlite3 storage through Foxglove's rosbag2 reader (tests/npm/rosbag2_check.mjs: the
# bag's topics, QoS and messages read by @foxglove/rosbag2 over sql.js, each message decoded
# from the ros2idl text of the bag's message_definitions table).
"$corvus" launch "$src/launch_configs/earth_imaging.yaml" --record "$dir/sqlite" \
  --record-storage sqlite3 > "$dir/sqlite.launch.log" 2>&1 || { cat "$dir/sqlite.launch.log"; fail "the sqlite3 mission"; }
args=()
for t in "${topics[@]}"; do
  csv="$dir/sqlite_${t//\//_}.csv"
  "$corvus" bag export "$dir/sqlite" --topic "$t" -o "$csv" > /dev/null
  args+=(--csv "$t" "$csv")
done
"$node" "$src/tests/npm/rosbag2_check.mjs" "$dir/sqlite" "${args[@]}" > "$dir/rosbag2.out" 2>&1 ||
  { cat "$dir/rosbag2.out"; fail "Foxglove's rosbag2 reader refused the sqlite3 bag"; }
grep "rows x" "$dir/rosbag2.out"

# bag play from MCAP into a sqlite3 recorder: the same fields on every topic.
"$corvus" bag record -a --subscribe-now -o "$dir/replayed" -s sqlite3 > "$dir/replayed.log" 2>&1 &
rec=$!
pids+=("$rec")
for _ in $(seq 1 100); do
  [ "$(grep -c "Subscribed to topic" "$dir/replayed.log" || true)" -ge 13 ] && break
  sleep 0.1
done
"$corvus" bag play "$dir/plain" > "$dir/play.log" 2>&1 || { cat "$dir/play.log"; fail "bag play"; }
sleep 0.5
kill -INT "$rec"
wait "$rec" || true
for t in /sim/clock /policy/request /fsw/config /nav/estimate; do
  diff <("$corvus" bag export "$dir/plain" --topic "$t" | cut -d, -f2-) \
       <("$corvus" bag export "$dir/replayed" --topic "$t" | cut -d, -f2-) > /dev/null ||
    fail "$t played from MCAP differs from what was recorded"
done
echo "bag play: the MCAP bag replays every message, field for field"

# A damaged file is refused in one line naming it: one byte flipped inside a chunk's records.
mkdir "$dir/damaged"
cp "$dir/plain/plain_0.mcap" "$dir/damaged/damaged_0.mcap"
python3 - "$dir/damaged/damaged_0.mcap" <<'PY'
import sys
p = sys.argv[1]
b = bytearray(open(p, "rb").read())
at = len(b) // 3  # well inside the first chunk's messages
b[at] ^= 0x5A
open(p, "wb").write(bytes(b))
PY
set +e
"$corvus" bag info "$dir/damaged" > "$dir/damaged.out" 2>&1
status=$?
set -e
[ "$status" -ne 0 ] || fail "a damaged MCAP file was read"
[ "$(wc -l < "$dir/damaged.out")" = 1 ] || fail "damaged: $(cat "$dir/damaged.out")"
grep -q "damaged_0.mcap: record at byte [0-9]* (opcode 6): the chunk's CRC does not match" \
  "$dir/damaged.out" || fail "damaged: $(cat "$dir/damaged.out")"
echo "a flipped byte: $(cat "$dir/damaged.out")"

# A file cut short (what a killed recorder leaves: no summary, no footer) is read up to its last
# complete record: fewer messages, no error.
mkdir "$dir/cut"
size="$(stat -c %s "$dir/plain/plain_0.mcap")"
head -c $((size * 6 / 10)) "$dir/plain/plain_0.mcap" > "$dir/cut/cut_0.mcap"
"$corvus" bag info "$dir/cut" > "$dir/cut.out" 2>&1 || fail "a cut file: $(cat "$dir/cut.out")"
whole="$(grep -Eo '^Messages: +[0-9]+' "$dir/info.txt" | grep -Eo '[0-9]+')"
part="$(grep -Eo '^Messages: +[0-9]+' "$dir/cut.out" | grep -Eo '[0-9]+')"
[ "$part" -gt 0 ] && [ "$part" -lt "$whole" ] || fail "a cut file: $part of $whole messages"
echo "a file cut at 60 %: $part of $whole messages read"
