#!/usr/bin/env bash
# Runs every libFuzzer target for a bounded time and prints, per target, the executions run,
# the corpus size and the crashes found (docs/reliability.md). `make fuzz` builds the targets
# (clang, ASan + UBSan) and calls this; CI runs it with a short budget.
#
#   scripts/fuzz.sh FUZZ_BIN_DIR [SECONDS_PER_TARGET] [TARGET...]
#
# Each target starts from its seed corpus (fuzz/corpus/<target>/, plus the shared models for
# the model formats when ../shared/data is there) and grows a working corpus in
# FUZZ_BIN_DIR/corpus/<target>/ (kept between runs). A crash, leak, timeout or out-of-memory
# input is written to FUZZ_BIN_DIR/artifacts/<target>/; the script exits 1 when any target
# found one. Fix it, then keep the input in tests/corpus/<target>/ as a regression case.
# FUZZ_SEED=N fixes libFuzzer's random seed (CI does, so a run is repeatable).
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:?usage: scripts/fuzz.sh FUZZ_BIN_DIR [SECONDS] [TARGET...]}
seconds=${2:-60}
shift $(( $# >= 2 ? 2 : $# ))
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$root"/fuzz/*_fuzz.cc; do n=$(basename "$f" _fuzz.cc); targets+=("$n"); done
fi

shared="$root/../shared/data/models"
extra_seeds() {
  case "$1" in
    gltf) [ -d "$shared/glTF2" ] && find "$shared/glTF2" -type d ;;
    obj_mtl) [ -d "$shared" ] && echo "$shared/OBJ" ;;
  esac
}

status=0
# FUZZ_SKIP="a b": targets to leave out (CI leaves out opencv_calibration, whose library has a
# known hang: fuzz/known-upstream/README.md).
if [ -n "${FUZZ_SKIP:-}" ]; then
  kept=()
  for t in "${targets[@]}"; do [[ " $FUZZ_SKIP " == *" $t "* ]] || kept+=("$t"); done
  targets=("${kept[@]}")
fi
printf '%-20s %12s %10s %8s  %s\n' target executions corpus crashes "first finding"
for t in "${targets[@]}"; do
  exe="$bin/${t}_fuzz"
  if [ ! -x "$exe" ]; then echo "fuzz: no target $exe (build with make fuzz)" >&2; status=1; continue; fi
  work="$bin/corpus/$t"
  artifacts="$bin/artifacts/$t"
  rm -rf "$artifacts"  # this run's findings only
  mkdir -p "$work" "$artifacts"
  seeds=("$root/fuzz/corpus/$t")
  [ -d "$root/tests/corpus/$t" ] && seeds+=("$root/tests/corpus/$t")
  while IFS= read -r d; do [ -n "$d" ] && seeds+=("$d"); done < <(extra_seeds "$t")
  if [ "$t" = conversion_table ]; then
    # A table made by the current code, so the seed always matches the format.
    "$exe" --write-seed="$work/current.lfdct" >/dev/null 2>&1 || true
  fi
  log="$bin/$t.log"
  # -rss_limit_mb and -timeout bound memory and time per input: a hang or an allocation a
  # file can demand without limit is a finding too.
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    LSAN_OPTIONS=suppressions="$root/scripts/lsan.supp" \
    "$exe" ${FUZZ_SEED:+-seed="$FUZZ_SEED"} -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$work" "${seeds[@]}" >"$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  corpus=$(find "$work" -type f | wc -l)
  crashes=$(find "$artifacts" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  first=$(find "$artifacts" -type f ! -name 'slow-unit-*' | head -1)
  printf '%-20s %12s %10s %8s  %s\n' "$t" "${execs:-?}" "$corpus" "$crashes" "${first:-}"
  if [ "$rc" -ne 0 ] || [ -n "$first" ]; then
    status=1
    grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error|SUMMARY' "$log" | sed 's/^/    /'
  fi
done
exit $status
