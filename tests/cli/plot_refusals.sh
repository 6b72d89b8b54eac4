# Sourced by the plot scripts' tests (needs their `fail`).
# refuses_corrupt_bag SCRIPT BAG DIR: a copy of BAG whose storage file (MCAP or sqlite3, not
# metadata.yaml) is garbage must be refused by SCRIPT with one line naming the bag, and nothing
# written.
refuses_corrupt_bag() {
  local script="$1" bag="$2" dir="$3" f
  cp -r "$bag" "$dir/corrupt"
  for f in "$dir/corrupt"/*; do
    [ "$(basename "$f")" = metadata.yaml ] || printf 'not a bag %.0s' $(seq 1 400) > "$f"
  done
  if "$script" "$dir/corrupt" "$dir/out2" > /dev/null 2> "$dir/err.txt"; then
    fail "a corrupt bag was accepted"
  fi
  [ "$(wc -l < "$dir/err.txt")" -eq 1 ] || fail "more than one line: $(cat "$dir/err.txt")"
  grep -q "$dir/corrupt" "$dir/err.txt" ||
    fail "the refusal does not name the bag: $(cat "$dir/err.txt")"
  [ ! -e "$dir/out2" ] || fail "a refused run wrote $dir/out2"
}
