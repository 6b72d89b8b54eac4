#!/usr/bin/env bash
# corvus train and corvus eval on 1, 2 and 3 MPI ranks (issue 19): the policy file, the checkpoint
# and the evaluation JSON must be the same bytes for any rank and thread count, and the same as a
# run without mpirun; a checkpoint made on 2 ranks resumes on 3 and on 1 to the same policy; a
# refusal is printed once; a rank killed mid-run stops the whole run with a non-zero exit and a
# line naming the rank, leaving the last checkpoint whole.
# Usage: ranks_test.sh CORVUS SOURCE_DIR MPIEXEC
# Traffic stays on this host: shared memory (vader) and self only, the runtime's TCP on lo.
set -euo pipefail
corvus="$1"
src="$2"
mpiexec="$3"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
if [ "$(id -u)" = 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_pml=ob1 OMPI_MCA_oob_tcp_if_include=lo OMPI_MCA_btl_tcp_if_include=lo
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_hwloc_base_binding_policy=none
ranks() { local n="$1"; shift; "$mpiexec" --oversubscribe -np "$n" "$@"; }
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || fail "$1 and $2 differ"; }
cfg="$src/tests/mpi"

# --- Training: one process, then 1, 2 and 3 ranks (2 threads on 2 ranks). -----------------------
train() {  # train NAME THREADS RUNNER...
  local name="$1" threads="$2"; shift 2
  "$@" train --scenario earth_imaging --config "$cfg/train_small.yaml" --seed 7 \
    --threads "$threads" --out "$dir/$name.policy" --log "$dir/$name.csv" > "$dir/$name.out" 2>&1 ||
    { cat "$dir/$name.out"; fail "training $name"; }
}
train plain 1 "$corvus"
train r1 1 ranks 1 "$corvus"
train r2 2 ranks 2 "$corvus"
train r3 1 ranks 3 "$corvus"
grep -q "on each of 3 ranks" "$dir/r3.out" || fail "the 3-rank banner: $(cat "$dir/r3.out")"
for r in r1 r2 r3; do
  same "$dir/plain.policy" "$dir/$r.policy"
  same "$dir/plain.policy.ckpt" "$dir/$r.policy.ckpt"
  # The log, all but the last column (steps per second: wall time).
  diff <(cut -d, -f1-13 "$dir/plain.csv") <(cut -d, -f1-13 "$dir/$r.csv") > /dev/null ||
    fail "the log of $r differs from one process's"
  [ "$(wc -l < "$dir/$r.csv")" = 3 ] || fail "$r.csv: expected a header and 2 rows"
done
# Rank 0 alone prints: one banner and one "wrote" line.
[ "$(grep -c '^corvus train:' "$dir/r3.out")" = 1 ] || fail "banners: $(cat "$dir/r3.out")"
[ "$(grep -c '^wrote ' "$dir/r3.out")" = 1 ] || fail "wrote lines: $(cat "$dir/r3.out")"
echo "train: the policy, checkpoint and log are the same bytes on 1 process and 1, 2, 3 ranks"

# --- Resume a 2-rank checkpoint on 3 ranks and in one process. ----------------------------------
resume() {  # resume NAME [runner...]
  local name="$1"; shift
  "$@" train --scenario earth_imaging --config "$cfg/train_small_longer.yaml" \
    --resume "$dir/r2.policy.ckpt" --out "$dir/$name.policy" > "$dir/$name.out" 2>&1 ||
    { cat "$dir/$name.out"; fail "resuming $name"; }
}
resume resumed_plain "$corvus"
resume resumed_r3 ranks 3 "$corvus"
same "$dir/resumed_plain.policy" "$dir/resumed_r3.policy"
cmp -s "$dir/resumed_plain.policy" "$dir/plain.policy" && fail "the resumed policy did not train"
echo "resume: a 2-rank checkpoint resumes to the same policy on 3 ranks and in one process"

# --- Evaluation: the JSON of every scenario, one process against 2 and 3 ranks. -----------------
evaluate() {  # evaluate NAME RUNNER... -- EVAL ARGS...
  local name="$1"; shift
  local runner=()
  while [ "$1" != "--" ]; do runner+=("$1"); shift; done
  shift
  "${runner[@]}" eval "$@" --json "$dir/$name.json" > "$dir/$name.out" 2>&1 ||
    { cat "$dir/$name.out"; fail "eval $name"; }
}
for case in earth_imaging small_body low_thrust; do
  case "$case" in
    earth_imaging) args=(--scenario earth_imaging --policy "$src/policy/trained/earth_imaging.yaml"
                         --episodes 7 --seed 300) ;;
    small_body) args=(--scenario small_body --policy "$src/policy/trained/small_body.yaml"
                      --episodes 3 --seed 40 --set episode.horizon_s=400000 --remove-window 3) ;;
    low_thrust) args=(--scenario low_thrust --policy "$src/policy/trained/low_thrust_mte1.yaml"
                      --episodes 5 --seed 11 --set environment=missed_thrust) ;;
  esac
  evaluate "${case}_plain" "$corvus" -- "${args[@]}"
  evaluate "${case}_r2" ranks 2 "$corvus" -- "${args[@]}"
  evaluate "${case}_r3" ranks 3 "$corvus" -- "${args[@]}"
  same "$dir/${case}_plain.json" "$dir/${case}_r2.json"
  same "$dir/${case}_plain.json" "$dir/${case}_r3.json"
  [ "$(grep -c 'episodes=' "$dir/${case}_r3.out")" -le 1 ] || fail "$case: summaries from several ranks"
done
echo "eval: the JSON of earth_imaging, small_body and low_thrust is the same bytes on 1, 2, 3 ranks"

# --- Refusals agreed on: one line, from rank 0, and a non-zero exit. ------------------------------
set +e
ranks 2 "$corvus" train --scenario earth_imaging --config "$dir/missing.yaml" \
  --out "$dir/x.policy" > "$dir/refusal.out" 2>&1
status=$?
ranks 3 "$corvus" train --scenario earth_imaging --config "$cfg/train_long.yaml" \
  --out "$dir/y.policy" > "$dir/too_many.out" 2>&1
status_many=$?
set -e
[ "$status" -ne 0 ] || fail "a missing config was accepted on 2 ranks"
[ "$(grep -c 'missing.yaml' "$dir/refusal.out")" = 1 ] || fail "refusal lines: $(cat "$dir/refusal.out")"
[ "$status_many" -ne 0 ] || fail "3 ranks for 2 environments were accepted"
grep -q "num_envs: 2 environments cannot be shared by 3 ranks" "$dir/too_many.out" ||
  fail "3 ranks for 2 envs: $(cat "$dir/too_many.out")"
grep -q "^corvus train:" "$dir/too_many.out" && fail "a refused run printed its banner"
[ ! -e "$dir/x.policy" ] && [ ! -e "$dir/y.policy" ] && [ ! -e "$dir/y.policy.ckpt" ] ||
  fail "a refused run wrote files"
echo "refusals: one line each on 2 and 3 ranks, nothing written"

# --- A rank that dies. --------------------------------------------------------------------------
ranks 2 "$corvus" train --scenario earth_imaging --config "$cfg/train_long.yaml" --seed 3 \
  --out "$dir/long.policy" > "$dir/killed.out" 2>&1 &
launcher=$!
for _ in $(seq 1 300); do  # wait for rank 1 and the third checkpoint
  rank1=""
  for pid in $(pgrep -f -- "--out $dir/long.policy" || true); do
    if tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then
      rank1="$pid"
    fi
  done
  if [ -n "$rank1" ] && [ -f "$dir/long.policy.ckpt" ] &&
     grep -Eq '"updates": "([3-9]|[1-9][0-9]+)"' "$dir/long.policy.ckpt" 2>/dev/null; then
    break
  fi
  sleep 0.1
done
[ -n "$rank1" ] || { kill "$launcher"; fail "rank 1 of the long run not found"; }
kill -KILL "$rank1"
set +e
wait "$launcher"
status=$?
set -e
[ "$status" -ne 0 ] || fail "the run went on with a dead rank"
grep -Eq "rank 1 .*(exited on signal 9|killed)|process rank 1" "$dir/killed.out" ||
  fail "no line names rank 1: $(cat "$dir/killed.out")"
# The last checkpoint is whole: it resumes, in one process, for 2 more updates of 128 steps.
done_steps="$(grep -Eo '^steps_trained: [0-9]+' "$dir/long.policy.ckpt" | cut -d' ' -f2)"
sed "s/^total_steps: .*/total_steps: $((done_steps + 256))/" "$cfg/train_long.yaml" > "$dir/long_short.yaml"
"$corvus" train --scenario earth_imaging --config "$dir/long_short.yaml" \
  --resume "$dir/long.policy.ckpt" --out "$dir/after.policy" > "$dir/after.out" 2>&1 ||
  { cat "$dir/after.out"; fail "the checkpoint left by the killed run does not resume"; }
echo "a killed rank: exit $status, '$(grep -Eo "process rank 1[^.]*" "$dir/killed.out" | head -1)'; the checkpoint resumes"

# --- SIGINT to every rank (what Slurm's --signal=INT@T sends a job step's tasks): the ranks agree
# to stop at the end of an update, rank 0 writes the checkpoint, and it resumes. ------------------
rm -f "$dir/long.policy.ckpt"
ranks 2 "$corvus" train --scenario earth_imaging --config "$cfg/train_long.yaml" --seed 3 \
  --out "$dir/long.policy" > "$dir/interrupted.out" 2>&1 &
launcher=$!
pids=""
for _ in $(seq 1 300); do
  pids="$(for pid in $(pgrep -f -- "--out $dir/long.policy" || true); do
            tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -q '^OMPI_COMM_WORLD_RANK=' &&
              echo "$pid"; done || true)"
  if [ "$(echo "$pids" | grep -c .)" = 2 ] && [ -f "$dir/long.policy.ckpt" ]; then break; fi
  sleep 0.1
done
[ "$(echo "$pids" | grep -c .)" = 2 ] || { kill "$launcher"; fail "the 2 ranks were not found"; }
kill -INT $pids
set +e
wait "$launcher"
status=$?
set -e
grep -q "^interrupted after update" "$dir/interrupted.out" ||
  fail "no interrupted line (exit $status): $(cat "$dir/interrupted.out")"
[ ! -e "$dir/long.policy" ] || fail "an interrupted run wrote its final policy"
done_steps="$(grep -Eo '^steps_trained: [0-9]+' "$dir/long.policy.ckpt" | cut -d' ' -f2)"
sed "s/^total_steps: .*/total_steps: $((done_steps + 256))/" "$cfg/train_long.yaml" > "$dir/long_short.yaml"
"$corvus" train --scenario earth_imaging --config "$dir/long_short.yaml" \
  --resume "$dir/long.policy.ckpt" --out "$dir/after_int.policy" > "$dir/after_int.out" 2>&1 ||
  { cat "$dir/interrupted.out" "$dir/after_int.out"; fail "the interrupted run's checkpoint does not resume"; }
echo "SIGINT to both ranks: exit $status after update $(grep -Eo 'after update [0-9]+' "$dir/interrupted.out" | cut -d' ' -f3), the checkpoint resumes in one process"
