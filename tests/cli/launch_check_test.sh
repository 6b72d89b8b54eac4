#!/usr/bin/env bash
# launch_check_test.sh CASE CORVUS SOURCE_DIR: `corvus launch` refuses, in one line and before any
# node starts, a graph whose node parameters or files are bad (issue 18). Each case makes its bad
# input from the shipped files in a temporary directory, then runs expect_failure.sh on the launch.
set -u
case_name="$1"
corvus="$2"
source_dir="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
export CORVUS_DOMAIN_ID=209
launch_file="$source_dir/launch_configs/earth_imaging.yaml"
policy="$source_dir/policy/trained/earth_imaging.yaml"
args=()
case "$case_name" in
  policy_truncated)
    head -c 6000 "$policy" > "$tmp/policy.yaml"
    pattern="node 'policy': corvus-policy\[policy\]: error: $tmp/policy.yaml: network.actor: expected 10948 weights.*truncated"
    args=(--set "nodes.policy.parameters.policy=$tmp/policy.yaml")
    ;;
  policy_nan)
    # The first actor weight replaced by nan.
    awk 'BEGIN{done=0} /actor: \|/{a=1; print; next} a==1 && !done {sub(/^ *[^ ]+/, "    nan"); done=1} {print}' \
      "$policy" > "$tmp/policy.yaml"
    pattern="node 'policy': .*$tmp/policy.yaml: network.actor\[0\]: 'nan' is not finite"
    args=(--set "nodes.policy.parameters.policy=$tmp/policy.yaml")
    ;;
  policy_other_scenario)
    pattern="node 'policy': .*small_body.yaml: scenario: expected 'earth_imaging', the file has 'small_body'"
    args=(--set "nodes.policy.parameters.policy=$source_dir/policy/trained/small_body.yaml")
    ;;
  safe_mode_unknown)
    pattern="node 'executive': .*safe_mode: 'warp' is not one of: image_a, image_b, charge, momentum_dump"
    args=(--set "nodes.executive.parameters.safe_mode=warp")
    ;;
  nav_mode_of_another_scenario)
    pattern="node 'nav': .*mode: 'ekf' is the small_body estimator; earth_imaging flies truth"
    args=(--set "nodes.nav.parameters.mode=ekf")
    ;;
  profile_not_dds)
    sed "s|^launch: earth_imaging|launch: earth_imaging\nprofile: /etc/passwd|; s|\.\./policy/|$source_dir/policy/|" \
      "$launch_file" > "$tmp/launch.yaml"
    launch_file="$tmp/launch.yaml"
    pattern="node '[a-z]+': corvus-[a-z]+\[[a-z]+\]: error: DDS profile /etc/passwd: rejected by Fast DDS"
    ;;
  *)
    echo "unknown case $case_name"
    exit 1
    ;;
esac
# Nothing started: the refusal says so, and the summary the sim would write does not exist.
"$here/expect_failure.sh" "FAILED: .*$pattern.*; nothing was started$" \
  "$corvus" launch "$launch_file" --summary "$tmp/summary.json" "${args[@]}" || exit 1
if [ -e "$tmp/summary.json" ]; then
  echo "a summary was written: a node ran"
  exit 1
fi
