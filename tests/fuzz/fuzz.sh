#!/usr/bin/env bash
# tests/fuzz/fuzz.sh replay BUILD NAME...   every seed (corpus/NAME) and past crasher (regress/NAME)
#                                            through BUILD/replay-NAME (make test, make asan)
# tests/fuzz/fuzz.sh run BUILD SECONDS NAME...   libFuzzer BUILD/fuzz-NAME for SECONDS each, one at
#                                            a time (make fuzz); prints executions, cov, ft and
#                                            findings per harness; exits 1 if anything was found
# The committed corpora are read-only here: new inputs go to BUILD/fuzz-work/NAME/corpus, crash
# files to BUILD/fuzz-work/NAME/findings (add a minimized one to regress/NAME once fixed); every
# run appends its figures to BUILD/fuzz-work/history.txt.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
mode=$1 build=$2
shift 2

if [ "$mode" = replay ]; then
  for n in "$@"; do
    "$build/replay-$n" "$here/corpus/$n" "$here/regress/$n" || { echo "fuzz replay: harness '$n' failed" >&2; exit 1; }
  done
  exit 0
fi

[ "$mode" = run ] || { echo "usage: $0 replay|run BUILD [SECONDS] NAME..." >&2; exit 2; }
secs=$1
shift
found=0
summary=()
for n in "$@"; do
  work="$build/fuzz-work/$n"
  mkdir -p "$work/corpus" "$work/findings"
  log="$work/last.log"
  touch "$work/started"
  regress=""
  [ -d "$here/regress/$n" ] && regress="$here/regress/$n"
  echo "fuzz: $n for ${secs} s (log: $log)"
  # ASan must return NULL for a huge request instead of aborting: the readers handle that
  # themselves (a DEM header may ask for any grid size); -malloc_limit_mb then reports what
  # is really excessive
  ASAN_OPTIONS=allocator_may_return_null=1:${ASAN_OPTIONS:-} UBSAN_OPTIONS=print_stacktrace=1:${UBSAN_OPTIONS:-} \
    nice -n 19 "$build/fuzz-$n" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/findings/" "$work/corpus" "$here/corpus/$n" $regress >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  nfind=$(find "$work/findings" -type f -newer "$work/started" | wc -l)
  if [ "$rc" -ne 0 ] || [ "$nfind" -gt 0 ]; then
    found=1
    grep -m1 -E 'ERROR|invariant violated|runtime error' "$log" >&2
  fi
  summary+=("$(printf '%-11s %6s s  execs %10s  cov %6s  ft %7s  findings %s' "$n" "$secs" "${execs:-?}" "${cov:-?}" \
    "${ft:-?}" "$nfind")")
  # one line per run, so that the totals over several runs can be added up
  echo "$(date -u +%FT%TZ) ${summary[-1]}" >>"$build/fuzz-work/history.txt"
done
echo "fuzz summary (findings in $build/fuzz-work/NAME/findings):"
printf '  %s\n' "${summary[@]}"
exit "$found"
