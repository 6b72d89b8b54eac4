#!/usr/bin/env bash
# scripts/plot_small_body on a recorded seven-day small_body mission with the EKF and the
# navigation mode (Table 8's policy, seed 1000; about 6 s of graph): every PNG written is read
# back by matplotlib's image reader (not ours) and must be a picture of plausible size; the
# numbers the script computes from the bag's topics (/nav/estimate against /sim/truth, /sim/science,
# /fsw/config, /policy/request) must equal `corvus eval --json` of the same seed, policy and
# observation (in process, no graph), Fig. 16's decision counts per decade of ||diag P|| included.
# A mission flown on the truth has no covariance: Figs. 14 and 16 are left out with a note. A
# corrupt bag is refused with one line naming it and nothing written.
# Usage: plot_small_body_test.sh CORVUS SOURCE_DIR [DOMAIN]
set -euo pipefail
corvus="$1"
src="$2"
export CORVUS_DOMAIN_ID="${3:-213}"
export CORVUS="$corvus"  # the binary the script reads the bags with
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
policy="$src/policy/trained/small_body_navigation.yaml"
"$corvus" launch "$src/launch_configs/small_body.yaml" \
  --set 'parameters.set=[mdp.observation=ekf, mdp.navigation_action=true]' \
  --set "nodes.policy.parameters.policy=$policy" --record "$dir/nav" > "$dir/nav.log" 2>&1 ||
  fail "the launch failed: $(tail -n 5 "$dir/nav.log")"
"$corvus" eval --scenario small_body --policy "$policy" --episodes 1 --seed 1000 \
  --set mdp.observation=ekf --set mdp.navigation_action=true --json "$dir/eval.json" > /dev/null
"$src/scripts/plot_small_body" "$dir/nav" "$dir/out" > "$dir/printed.txt"
cat "$dir/printed.txt"
/usr/bin/python3 "$src/tests/cli/check_png.py" 400 600 \
  $(for f in fig11_map_coverage fig13_hill_trajectory fig14_ekf_error fig15_resources fig16_covariance; do echo "$dir/out/$f.png"; done)
# On a difference, the launch's own account (CI once saw a mean position error 0.04 % off with
# every integer equal): its nodes' warning and rejection lines.
explain() {
  grep -E "joined|safe|late|held|reject|warn|WARN" "$dir/nav.log" | head -n 20 >&2 || true
  fail "the bag's numbers differ from corvus eval's"
}
/usr/bin/python3 - "$dir/printed.txt" "$dir/eval.json" <<'PY' || explain
import json, sys
printed, bins, counts = {}, None, {}
for line in open(sys.argv[1]):
    parts = line.split()
    if line.startswith("  covariance_bin_steps"):
        bins = [int(x) for x in parts[1:]]
    elif line.startswith("  action counts"):
        counts = dict(kv.rstrip(",").split("=") for kv in parts[3:])
    elif len(parts) == 2 and line.startswith("  "):
        try:
            printed[parts[0]] = float(parts[1])
        except ValueError:
            pass
ev = json.load(open(sys.argv[2]))["episodes"][0]
print({k: printed.get(k) for k in ("images_collected", "map_collected_6pm", "navigation_updates",
                                   "mean_position_error_m")})
for k in ("steps", "images_collected", "images_downlinked", "map_collected_6pm", "map_collected_2pm",
          "map_collected_10am", "map_downlinked_6pm", "map_downlinked_2pm", "map_downlinked_10am",
          "waypoint_changes", "moves_refused", "navigation_updates"):
    assert printed[k] == ev[k], (k, printed[k], ev[k])
for k in ("reward", "delta_v_m_s", "mean_position_error_m", "max_position_error_m", "min_charge_fraction",
          "max_buffer_fraction"):
    assert abs(printed[k] - ev[k]) <= 1e-5 * abs(ev[k]), (k, printed[k], ev[k])
assert printed["navigation_updates"] > 0 and printed["images_collected"] > 0
assert bins == ev["covariance_bin_steps"], (bins, ev["covariance_bin_steps"])
assert {k: int(v) for k, v in counts.items()} == {k: v for k, v in ev["action_counts"].items() if v}, counts
PY
# On the truth there is no covariance: the EKF figures are left out, saying so; the others drawn.
"$corvus" launch "$src/launch_configs/small_body.yaml" --record "$dir/truth" > "$dir/truth.log" 2>&1 ||
  fail "the truth launch failed: $(tail -n 5 "$dir/truth.log")"
"$src/scripts/plot_small_body" "$dir/truth" "$dir/out_truth" > /dev/null 2> "$dir/notes.txt"
grep -q "no EKF covariance" "$dir/notes.txt" || fail "no note for the missing covariance: $(cat "$dir/notes.txt")"
for f in fig11_map_coverage fig13_hill_trajectory fig15_resources; do
  [ -f "$dir/out_truth/$f.png" ] || fail "the truth bag's $f.png was not written"
done
[ ! -e "$dir/out_truth/fig14_ekf_error.png" ] || fail "fig14 drawn without a covariance"
# A corrupt bag is refused with one line naming it, and nothing is written.
source "$src/tests/cli/plot_refusals.sh"
refuses_corrupt_bag "$src/scripts/plot_small_body" "$dir/nav" "$dir"
echo "plot_small_body: OK"
