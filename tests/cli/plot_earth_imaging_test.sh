#!/usr/bin/env bash
# scripts/plot_earth_imaging on two recorded Boulder missions (seed 1000009: the Boulder-only
# policy, whose saturated-wheel override the figures mark, and the same seed with the policy
# trained without mode-switch failures, for Fig. 5). Every PNG written is read back by
# matplotlib's image reader (not ours) and must be a picture of plausible size; the numbers the
# script prints from the bag's topics must equal `corvus eval --json` of the same seed and policy
# (in process, no graph); a corrupt bag is refused with one line naming it and nothing written.
# Usage: plot_earth_imaging_test.sh CORVUS SOURCE_DIR [DOMAIN]
set -euo pipefail
corvus="$1"
src="$2"
export CORVUS_DOMAIN_ID="${3:-212}"
export CORVUS="$corvus"  # the binary the script reads the bags with
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
seed=1000009
for p in boulder_only boulder_only_no_switch_failures; do
  "$corvus" launch "$src/launch_configs/earth_imaging.yaml" \
    --set "nodes.policy.parameters.policy=$src/policy/trained/earth_imaging_$p.yaml" \
    --set "nodes.sim.parameters.seed=$seed" --record "$dir/$p" > "$dir/$p.log" 2>&1 ||
    fail "the $p launch failed: $(tail -n 5 "$dir/$p.log")"
done
"$corvus" eval --scenario earth_imaging --policy "$src/policy/trained/earth_imaging_boulder_only.yaml" \
  --episodes 1 --seed "$seed" --json "$dir/eval.json" > /dev/null
"$src/scripts/plot_earth_imaging" "$dir/boulder_only" "$dir/boulder_only_no_switch_failures" "$dir/out" \
  > "$dir/printed.txt"
cat "$dir/printed.txt"
/usr/bin/python3 "$src/tests/cli/check_png.py" 300 600 \
  $(for f in fig5_action_history fig6_boulder fig7_imaging_closeup; do echo "$dir/out/$f.png"; done)
# The printed numbers against the in-process evaluation of the same episode.
/usr/bin/python3 - "$dir/printed.txt" "$dir/eval.json" <<'PY'
import json, sys
printed, ev = {}, json.load(open(sys.argv[2]))["episodes"][0]
for line in open(sys.argv[1]):
    parts = line.split()
    if len(parts) == 2 and line.startswith("  "):
        try:
            printed[parts[0]] = float(parts[1])
        except ValueError:
            pass
    if line.startswith("  shield overrides by rule"):
        rules = line.split("rule", 1)[1].split()
print({k: printed.get(k) for k in ("passes", "images_a", "images_b", "shield_overrides")})
for k in ("steps", "passes", "imaging_opportunities", "images_a", "images_b", "mode_switches",
          "mode_switch_failures"):
    assert printed[k] == ev[k], (k, printed[k], ev[k])
for k in ("fsm_match_fraction", "mean_attitude_error_imaging", "max_body_rate_rad_s", "return"):
    assert abs(printed[k] - ev[k]) <= 1e-5 * max(abs(ev[k]), 1e-12), (k, printed[k], ev[k])
assert printed["passes"] >= 1 and printed["images_a"] >= 1, "no pass: the test's episode should image"
want = {k: v for k, v in ev["shield_overrides"].items() if v}
assert printed["shield_overrides"] == sum(want.values()) >= 1, (printed["shield_overrides"], want)
assert rules == [f"{k}={v}" for k, v in sorted(want.items())], (rules, want)
PY
# Fig. 5 lists both runs (the policy name rides in /policy/request's 32-character Name).
[ "$(grep -c "^  $dir/boulder_only.*: earth_imaging_boulder_only.*, seed $seed: " "$dir/printed.txt")" -eq 2 ] ||
  fail "Fig. 5 does not list both runs"
# A corrupt bag is refused with one line naming it, and nothing is written.
source "$src/tests/cli/plot_refusals.sh"
refuses_corrupt_bag "$src/scripts/plot_earth_imaging" "$dir/boulder_only" "$dir"
# The eval JSON has no steps: refused, naming it.
if "$src/scripts/plot_earth_imaging" "$dir/eval.json" "$dir/out3" > /dev/null 2> "$dir/err.txt"; then
  fail "an eval JSON was accepted"
fi
grep -q "eval.json" "$dir/err.txt" || fail "the refusal does not name the JSON: $(cat "$dir/err.txt")"
echo "plot_earth_imaging: OK"
