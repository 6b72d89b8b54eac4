#!/usr/bin/env bash
# scripts/plot_low_thrust on `corvus eval` output: a few episodes of π_unp and π_mte1 (deterministic
# and Monte Carlo files), then every PNG written is read back by matplotlib's image reader (not
# ours) and must be a picture of plausible size. Usage: plot_low_thrust_test.sh CORVUS SOURCE_DIR
set -euo pipefail
corvus="$1"
src="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
for p in unp mte1; do
  "$corvus" eval --scenario low_thrust --policy "$src/policy/trained/low_thrust_$p.yaml" \
    --episodes 1 --json "$dir/t5_${p}_off.json" > /dev/null
done
"$corvus" eval --scenario low_thrust --policy "$src/policy/trained/low_thrust_mte1.yaml" \
  --episodes 20 --set environment=missed_thrust --json "$dir/t6_mte1_off.json" > /dev/null
"$corvus" eval --scenario low_thrust --policy "$src/policy/trained/low_thrust_unp.yaml" \
  --episodes 20 --set environment=state --json "$dir/t6_unp_in_state_off.json" > /dev/null
"$src/scripts/plot_low_thrust" "$dir" "$dir/out" 2> "$dir/notes.txt"
/usr/bin/python3 "$src/tests/cli/check_png.py" 300 300 \
  $(for f in fig2_trajectories fig3_delta_v fig4_monte_carlo fig5_mte; do echo "$dir/out/$f.png"; done)
# A corrupt file is refused with one line naming it.
echo '{"episodes": [' > "$dir/t5_st_off.json"
if "$src/scripts/plot_low_thrust" "$dir" "$dir/out" 2> "$dir/err.txt"; then
  echo "a corrupt t5_st_off.json was accepted" >&2
  exit 1
fi
grep -q "t5_st_off.json" "$dir/err.txt"
