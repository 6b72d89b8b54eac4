#!/usr/bin/env bash
# A graph across two machines without leaving this one (issue 17): two network namespaces made
# here ("flight computer" and "simulation host", a veth pair between them, addresses only inside
# them, each with its own /dev/shm so shared memory cannot cross), launch_configs/
# earth_imaging_two_hosts.yaml started in each with `corvus launch --host NAME`:
#  1. discovery through the Fast DDS discovery server the simulation host's launcher starts: the
#     mission's summary equals `corvus eval --episodes 1` of the same seed, field for field;
#  2. the same with SIMPLE discovery announced to both addresses (discovery: peers);
#  3. peers, secured (`--security`, one keystore for both hosts): the same summary;
#  4. paced at 360x (a step every 0.5 s), the link cut for 3 s (`ip link set ... down`): the
#     spacecraft falls back to its safe mode (the sim's watchdog, as the flight computer hears
#     nothing), and the graph recovers when the link is back, as the summary records.
# The namespaces are removed whatever happens. Without the rights to make them, the test says so
# and exits 77 (ctest: skipped).
# Usage: multi_host_test.sh CORVUS SOURCE_DIR DOMAIN
set -euo pipefail
corvus="$(readlink -f "$1")"
src="$(readlink -f "$2")"
domain="$3"
dir="$(mktemp -d)"
tag="$$"
fc="cvs_fc_$tag"
sh_ns="cvs_sim_$tag"
veth_fc="cvf$tag"
veth_sim="cvs$tag"
fc_addr=10.250.77.1
sim_addr=10.250.77.2
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2> /dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null || true; done
  ip netns del "$fc" 2> /dev/null || true
  ip netns del "$sh_ns" 2> /dev/null || true
  if [ -n "${CORVUS_KEEP_TEST_DIR:-}" ]; then echo "kept $dir" >&2; else rm -rf "$dir"; fi
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

if ! ip netns add "$fc" 2> "$dir/netns.err"; then
  echo "SKIP: cannot make a network namespace here ($(head -n 1 "$dir/netns.err")): multi-host" \
       "runs need root (CAP_SYS_ADMIN, CAP_NET_ADMIN)"
  exit 77
fi
ip netns add "$sh_ns"
ip link add "$veth_fc" type veth peer name "$veth_sim"
ip link set "$veth_fc" netns "$fc"
ip link set "$veth_sim" netns "$sh_ns"
ip -n "$fc" addr add "$fc_addr/24" dev "$veth_fc"
ip -n "$sh_ns" addr add "$sim_addr/24" dev "$veth_sim"
for ns in "$fc" "$sh_ns"; do ip -n "$ns" link set lo up; done
ip -n "$fc" link set "$veth_fc" up
ip -n "$sh_ns" link set "$veth_sim" up

# in_host NS CMD...: CMD in namespace NS with a /dev/shm of its own (ip netns exec runs it in a
# mount namespace of its own, so the mount stays there).
in_host() {
  local ns="$1"; shift
  ip netns exec "$ns" sh -c 'mount -t tmpfs -o size=512m tmpfs /dev/shm && exec "$@"' sh "$@"
}

two_host_mission() {  # two_host_mission NAME FILE [launch options]: both shares, the summary
  local name="$1" file="$2"; shift 2
  local addresses=(--set "hosts.flight.address=$fc_addr" --set "hosts.simulation.address=$sim_addr")
  CORVUS_DOMAIN_ID="$domain" in_host "$sh_ns" "$corvus" launch "$file" --host simulation \
    "${addresses[@]}" --summary "$dir/$name.json" "$@" > "$dir/$name.sim.log" 2>&1 &
  local sim_launch=$!
  pids+=("$sim_launch")
  CORVUS_DOMAIN_ID="$domain" in_host "$fc" "$corvus" launch "$file" --host flight \
    "${addresses[@]}" "$@" > "$dir/$name.flight.log" 2>&1 &
  local flight_launch=$!
  pids+=("$flight_launch")
  local rc=0
  wait "$sim_launch" || rc=$?
  [ "$rc" -eq 0 ] || { cat "$dir/$name.sim.log"; fail "$name: the simulation host's launch exited $rc"; }
  rc=0
  wait "$flight_launch" || rc=$?
  [ "$rc" -eq 0 ] || { cat "$dir/$name.flight.log"; fail "$name: the flight computer's launch exited $rc"; }
  grep -q "OK: mission complete: sim exited 0" "$dir/$name.sim.log" || fail "$name: no mission"
  grep -q "OK: every node finished with exit 0" "$dir/$name.flight.log" ||
    fail "$name: the flight share did not end cleanly: $(tail -n 5 "$dir/$name.flight.log")"
}

same_as_eval() {  # same_as_eval NAME: every field of the summary but `graph` equals eval's
  python3 - "$dir/$1.json" "$dir/eval.json" <<'PY'
import json, sys
graph, offline = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
graph.pop("graph")
assert set(graph) == set(offline), (sorted(set(graph) ^ set(offline)))
def leaves(x, path=""):
    if isinstance(x, dict):
        for k, v in x.items(): yield from leaves(v, f"{path}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x): yield from leaves(v, f"{path}[{i}]")
    else:
        yield path, x
a, b = dict(leaves(graph)), dict(leaves(offline))
diff = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
assert not diff, f"{len(diff)} fields differ, e.g. {diff[:5]}"
print(f"  {len(a)} fields equal eval's; trajectory hash {graph['episodes'][0]['trajectory_hash']}")
PY
}

"$corvus" eval --scenario earth_imaging --policy "$src/policy/trained/earth_imaging.yaml" \
  --episodes 1 --seed 1000000 --json "$dir/eval.json" > /dev/null

# 1. The discovery server on the simulation host.
two_host_mission server "$src/launch_configs/earth_imaging_two_hosts.yaml"
grep -q "started discovery" "$dir/server.sim.log" || fail "no discovery server was started"
echo "1. discovery server: the mission flew across the two namespaces"
same_as_eval server
for ns in "$fc" "$sh_ns"; do
  bytes="$(ip netns exec "$ns" cat "/sys/class/net/$([ "$ns" = "$fc" ] && echo "$veth_fc" || echo "$veth_sim")/statistics/tx_bytes")"
  [ "$bytes" -gt 10000 ] || fail "only $bytes bytes left $ns over the veth link"
  echo "  $ns sent $bytes bytes over the veth link"
done

# 2. SIMPLE discovery, announced to both addresses (the same file with discovery: peers).
sed -e 's|^discovery: .*|discovery: {mode: peers}|' \
    -e "s|\.\./policy/trained/|$src/policy/trained/|" \
    "$src/launch_configs/earth_imaging_two_hosts.yaml" > "$dir/two_hosts_peers.yaml"
two_host_mission peers "$dir/two_hosts_peers.yaml"
if grep -q "started discovery" "$dir/peers.sim.log"; then fail "a discovery server with mode: peers"; fi
echo "2. peers: the mission flew across the two namespaces"
same_as_eval peers

# 3. Secured: one keystore, made by whichever launch comes first, for both hosts; unicast peers
# (Debian's fast-discovery-server runs unsecured, so a secured graph cannot use it).
two_host_mission secured "$dir/two_hosts_peers.yaml" --security "$dir/keystore"
echo "3. secured: the mission flew across the two namespaces with DDS Security"
same_as_eval secured

# 4. Paced, the link cut for 3 s from 10 s into the mission (step ~20 of 90).
(
  sleep 10
  ip -n "$sh_ns" link set "$veth_sim" down
  date +%s.%N > "$dir/cut_down"
  sleep 3
  ip -n "$sh_ns" link set "$veth_sim" up
  date +%s.%N > "$dir/cut_up"
) &
cutter=$!
pids+=("$cutter")
two_host_mission cut "$src/launch_configs/earth_imaging_two_hosts.yaml" --pace 360
wait "$cutter"
grep -q "/fsw/config is back at step" "$dir/cut.sim.log" ||
  fail "the sim never had a configuration again: $(grep "sim\]" "$dir/cut.sim.log" | tail -n 5)"
# The executive enters its safe mode: on the steps it never heard of, or, when the reliable
# resend brings the held science before its clock, on the step whose command cannot come in time.
entered_safe_mode='executive\].*(never reached the executive|: safe mode \(charge)'
grep -E -q "$entered_safe_mode" "$dir/cut.flight.log" ||
  fail "the executive did not see the cut: $(grep "executive\]" "$dir/cut.flight.log" | tail -n 5)"
grep -E "$entered_safe_mode" "$dir/cut.flight.log" | head -n 1 | sed 's/^/  /'
python3 - "$dir/cut.json" <<'PY' || fail "the summary does not show the cut and the recovery"
import json, sys
g = json.load(open(sys.argv[1]))["graph"]
print("  graph:", {k: g[k] for k in ("steps", "configs_missing", "configs_late", "safe_mode_steps",
                                      "missing_config_intervals", "watchdog_intervals",
                                      "safe_mode_intervals")})
gaps = g["missing_config_intervals"]
assert gaps, "no step flew without its configuration"
# The flight computer hears nothing while the link is down, so it commands nothing: the sim's
# watchdog flies the safe configuration from the third missed configuration (charge, sun
# pointing), and the executive, once the science reaches it again, flies a step in its safe mode
# (the first step back after 3 or more it missed, or one whose command cannot come in time),
# then the policy's commands again.
assert g["watchdog_steps"] > 0, "the sim's watchdog flew nothing"
back = [iv for iv in g["safe_mode_intervals"] if gaps[0][0] <= iv[0] <= gaps[-1][1] + 1]
assert back, ("no executive safe mode at the cut's end", gaps, g["safe_mode_intervals"])
# 3 s of cut is 6 steps at 0.5 s; discovery and the reliable resends take a little more.
assert 3 <= g["configs_missing"] <= 20, g["configs_missing"]
assert all(b < g["steps"] - 20 for a, b in gaps), ("no recovery before the end", gaps)
print(f"  recovered: {g['configs_missing']} of {g['steps']} steps flown without a configuration,"
      f" the last at step {gaps[-1][1]}")
PY
echo "4. the link cut for 3 s: the watchdog, the executive's safe mode, then the graph recovered"
echo "multi_host: OK"
