#!/usr/bin/env bash
# bench/soak.sh [DAYS] [PACE] [DOMAIN]: the soak benchmark of issue 18. Flies small_body through
# the graph, paced, for DAYS simulated days (default 30) at PACE x wall clock (default 20000), and
# samples the launcher's and every node's resident memory, threads and open descriptors
# (/proc/PID) every 5 s. Prints one row per process: the first and the last sample, and the
# growth. Run it on an otherwise idle machine.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
days="${1:-30}"
pace="${2:-20000}"
export CORVUS_DOMAIN_ID="${3:-186}"
corvus="$top/build/bin/corvus"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
horizon=$(awk -v d="$days" 'BEGIN { printf "%d", d * 86400 }')
"$corvus" launch "$top/launch_configs/small_body.yaml" --pace "$pace" \
  --set "parameters.set=[episode.horizon_s=$horizon]" --summary "$out/summary.json" \
  > "$out/launch.log" 2>&1 &
launcher=$!
sample() {  # node pid rss_kb threads fds, for each child of the launcher
  for pid in "$launcher" $(ps -o pid= --ppid "$launcher" 2>/dev/null); do
    [ -r "/proc/$pid/status" ] || continue
    name=$(cat "/proc/$pid/comm" 2>/dev/null) || continue
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null) || continue
    threads=$(awk '/^Threads:/ {print $2}' "/proc/$pid/status" 2>/dev/null) || continue
    fds=$(ls "/proc/$pid/fd" 2>/dev/null | wc -l)
    echo "$name $pid $rss $threads $fds"
  done
}
sleep 5  # the start: checks, discovery, step 0
sample > "$out/first.txt"
while kill -0 "$launcher" 2>/dev/null; do
  sample > "$out/now.txt"
  [ -s "$out/now.txt" ] && cp "$out/now.txt" "$out/last.txt"
  sleep 5
done
wait "$launcher" || { echo "soak: the launch failed"; tail -5 "$out/launch.log"; exit 1; }
printf '%-16s %10s %10s %8s %8s %8s %8s %8s\n' node rss_kb rss_kb_end growth threads end fds end
join <(sort "$out/first.txt") <(sort "$out/last.txt") | awk '{
  printf "%-16s %10d %10d %7.1f%% %8d %8d %8d %8d\n", $1, $3, $7, 100 * ($7 - $3) / $3, $4, $8, $5, $9 }'
grep -E "episode done|OK:|FAILED" "$out/launch.log" | sed 's/^/soak: /'
