#!/usr/bin/env bash
# numeric_options_test.sh CORVUS SOURCE_DIR: every numeric option of the `corvus` command line and
# every number of the launch schema refuses what cannot be meant (issue 18's audit): NaN, the
# infinities, a value past the type or the documented range, a fraction where an integer is
# wanted. Each refusal must exit 2 with exactly one line on stderr that names the option or key,
# and write nothing. One row per option; docs/reliability.md lists the ranges.
set -u
corvus="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
source_dir="$(cd "$2" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
export CORVUS_DOMAIN_ID=209  # no participant is ever created; a refusal comes first
failures=0
cases=0

# refuse NAME [PROGRAM] ARGS...: `corvus ARGS` (or PROGRAM, an absolute path) must exit 2, print
# one stderr line holding NAME, and write nothing.
refuse() {
  local name="$1"
  shift
  cases=$((cases + 1))
  local err code lines
  local program="$corvus"
  case "$1" in /*) program="$1"; shift ;; esac
  err="$(timeout 30 "$program" "$@" 2>&1 >/dev/null)"
  code=$?
  lines=$(printf '%s\n' "$err" | grep -c .)
  if [ "$code" -ne 2 ] || [ "$lines" -ne 1 ] || ! printf '%s' "$err" | grep -qF -- "$name"; then
    echo "FAIL: corvus $* -> exit $code, $lines line(s), expected exit 2 and one line naming $name:"
    printf '%s\n' "$err" | head -5
    failures=$((failures + 1))
  fi
  if [ -n "$(ls -A "$tmp/out")" ]; then
    echo "FAIL: corvus $* wrote $(ls -A "$tmp/out")"
    failures=$((failures + 1))
    rm -rf "$tmp/out" && mkdir "$tmp/out"
  fi
}
mkdir "$tmp/out"

# The values no numeric option takes, and those only integers refuse.
never=(nan -nan inf -inf 1e400 -1e400 99999999999999999999 -99999999999999999999 "" 12abc)
fraction=(1.5 1e3)

# ---- the command line: "prefix|option|suffix|kind|bad values beyond the common ones" -------------
# kind: int (also refuses fractions), real. The extra values lie just outside each range.
lt="$source_dir/launch_configs/low_thrust.yaml"
while IFS='|' read -r prefix option suffix kind extra; do
  [ -z "$prefix" ] && continue
  values=("${never[@]}")
  [ "$kind" = int ] && values+=("${fraction[@]}")
  read -r -a more <<< "$extra"
  values+=("${more[@]}")
  for v in "${values[@]}"; do
    # shellcheck disable=SC2086  # prefix and suffix are word lists
    refuse "${option##*,}" $prefix "${option%%,*}" "$v" $suffix
  done
done <<EOF
bag record -o $tmp/out/bag|--domain-id|/sim/clock|int|-1 233
bag play $tmp|--domain-id||int|-1 233
bag play $tmp|-r,--rate||real|0 -1 1e-7 1000001
bag play $tmp|--wait-for-readers||real|-1 60.001
bench|--episodes||int|0 100001
bench|--seed||int|-1 18446744073709551616
bench dds|--round-trips||int|1999 10000001
bench dds|--warmup||int|-1 1000001
bench dds|--domain-id||int|-1 233
bench graph|--runs||int|0 1001
bench graph|--round-trips||int|1999 10000001
bench graph|--warmup||int|-1 1000001
bench graph|--paced-seconds||real|1.99 3600.1
bench graph|--domain-id||int|-1 228
bench small_body|--episodes||int|0 100001
bench small_body|--seed||int|-1 18446744073709551616
bench small_body|--runs||int|-1 1001
bench small_body|--domain-id||int|-1 233
bench low_thrust|--episodes||int|0 10000001
bench low_thrust|--seed||int|-1 18446744073709551616
bench low_thrust|--train-updates||int|-1 100001
eval|--episodes||int|0 1000001
eval|--seed||int|-1 18446744073709551616
eval --scenario small_body|--remove-window||int|0 -1 33
eval --scenario low_thrust|--missed-thrust-start-step||int|-1 40 1000000001
eval --scenario low_thrust --missed-thrust-start-step 3|--missed-thrust-steps||int|0 10001
fault inject --missed-thrust --wait 0|--start-step||int|-1 1000000000
fault inject --missed-thrust --start-step 3 --wait 0|--steps||int|0 10001
fault inject --missed-thrust --start-step 3 --wait 0|--id||int|-1 0 1 4294967296
fault inject --missed-thrust --start-step 3 --wait 0|--domain-id||int|-1 233
fault inject --missed-thrust --start-step 3|--wait||real|-1 3600.1
fault inject --missed-thrust --start-step 3 --wait 0|--min-readers||int|-1 1001
launch $lt --print|--pace||real|0 -1 1e-10 1.1e12
launch $lt --print|--sigint-grace||real|-1 3600.1
launch $lt --print|--sigterm-grace||real|-1 3600.1
optimize|--tolerance||real|0 -1 1.01
optimize|--max-evaluations||int|0 1000001
outage inject --station all --wait 0|--start||real|-1 1.1e9
outage inject --station all --start 0 --wait 0|--duration||real|0 -1 1.1e9
outage inject --station all --start 0 --wait 0|--id||int|-1 4294967296
outage inject --station all --start 0 --wait 0|--domain-id||int|-1 233
security create-keystore $tmp/out/ks|--days||int|0 36501
security create-keystore $tmp/out/ks|--domain-min||int|-1 233
security create-keystore $tmp/out/ks|--domain-max||int|-1 233
security create-enclave $tmp/out/ks sim --scenario earth_imaging|--days||int|0 36501
security create-enclave $tmp/out/ks sim --scenario earth_imaging|--domain-min||int|-1 233
security create-enclave $tmp/out/ks sim --scenario earth_imaging|--domain-max||int|-1 233
outage inject --station all --start 0|--wait||real|-1 3600.1
outage inject --station all --start 0 --wait 0|--min-readers||int|-1 1001
topic list|--domain-id||int|-1 233
topic list|--spin-time||real|0 0.09 60.1
topic info /sim/clock|--domain-id||int|-1 233
topic info /sim/clock|--spin-time||real|0 60.1
topic echo /sim/clock|--domain-id||int|-1 233
topic hz /sim/clock|--domain-id||int|-1 233
topic hz /sim/clock|-w,--window||int|0 -1 10000001 18446744073709551615
train --scenario small_body --config $tmp/none.yaml --out $tmp/out/p.yaml|--seed||int|-1 18446744073709551616
train --scenario small_body --config $tmp/none.yaml --out $tmp/out/p.yaml|--threads||int|0 1025
EOF

# ---- the launch schema: every number a launch file holds, through --set on a file that has them --
base="$tmp/launch.yaml"
sed -e "s#\.\./policy/#$source_dir/policy/#" "$lt" > "$base"
sed -i -e 's/^launch: low_thrust$/launch: low_thrust\ndomain_id: 5\nshutdown: {sigint_grace_s: 5, sigterm_grace_s: 3}/' \
  -e 's/^    node: ground$/    node: ground\n    respawn: true\n    respawn_delay: 1\n    respawn_max_retries: 2\n    start_delay: 0\n    parameters: {missed_thrust_start_step: 3, missed_thrust_steps: 1, outages: [{station: all, start_s: 0, duration_s: 1}]}/' \
  -e 's/{seed: 1000, mode: lockstep, config_deadline_s: 5}/{seed: 1000, mode: paced, rate: 1, clock_hz: 10, config_deadline_s: 5, observers: 0, watchdog_missed_configs: 3}/' \
  "$base"
if ! timeout 30 "$corvus" launch "$base" --print > /dev/null; then
  echo "FAIL: the base launch file is refused"
  exit 1
fi
yaml_never=(.nan nan .inf -.inf 1e400 99999999999999999999 -99999999999999999999 "'12abc'" "[1]" "{a: 1}")
while IFS='|' read -r key kind extra; do
  [ -z "$key" ] && continue
  values=("${yaml_never[@]}")
  [ "$kind" = int ] && values+=(1.5 1e3)
  read -r -a more <<< "$extra"
  values+=("${more[@]}")
  for v in "${values[@]}"; do
    refuse "$key" launch "$base" --print --set "$key=$v"
  done
done <<'EOF'
domain_id|int|-1 233
shutdown.sigint_grace_s|real|-1 3600.1
shutdown.sigterm_grace_s|real|-1 3600.1
nodes.ground.respawn_delay|real|-1 86401
nodes.ground.respawn_max_retries|int|-2 1000001
nodes.ground.start_delay|real|-1 86401
nodes.sim.parameters.seed|int|-1 18446744073709551616
nodes.sim.parameters.rate|real|0 -1 1e-10 1.1e12
nodes.sim.parameters.clock_hz|real|0 -1 0.0009 10001
nodes.sim.parameters.config_deadline_s|real|0 -1 0.0009 86401
nodes.sim.parameters.observers|int|-1 1001
nodes.sim.parameters.watchdog_missed_configs|int|-1 1000001
nodes.executive.parameters.command_deadline_s|real|0 -1 0.0009 86401
nodes.ground.parameters.missed_thrust_start_step|int|-1 1000000000
nodes.ground.parameters.missed_thrust_steps|int|0 10001
EOF
for v in .nan -1 1.1e9 1e400 "'x'"; do
  refuse "outages[0].start_s" launch "$base" --print --set \
    "nodes.ground.parameters.outages=[{station: all, start_s: $v, duration_s: 1}]"
  refuse "outages[0].duration_s" launch "$base" --print --set \
    "nodes.ground.parameters.outages=[{station: all, start_s: 0, duration_s: $v}]"
done
refuse "outages[0].duration_s" launch "$base" --print --set \
  "nodes.ground.parameters.outages=[{station: all, start_s: 0, duration_s: 0}]"

# ---- the node executables: their --domain-id, and --param numbers (the schema above) -----------
bin="$(dirname "$corvus")"
for v in "${never[@]}" -1 233 1.5; do
  refuse "--domain-id" "$bin/corvus-nav" --name nav --domain-id "$v" --param scenario=earth_imaging \
    --check
done
for v in .nan -1 0 0.0009 86401 1e400 "'x'"; do
  refuse "command_deadline_s" "$bin/corvus-executive" --name executive --domain-id 209 \
    --param scenario=earth_imaging --param "command_deadline_s=$v" --check
done
for v in -1 1.5 18446744073709551616 "'x'" ""; do
  refuse "seed" "$bin/corvus-sim" --name sim --domain-id 209 --param scenario=earth_imaging \
    --param "seed=$v" --check
done

echo "$cases refusals checked, $failures failure(s)"
[ "$failures" -eq 0 ]
