#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz preset: clang + ASan + UBSan) and runs each for
# AOVAL_FUZZ_SECONDS (default 45) on a seed corpus from tests/fuzz/corpus, scenes/ and
# ../shared/scenes. Fails on any crash, leak, timeout or sanitizer report; the input that caused
# it is left in build/fuzz/artifacts/ (add it to tests/fuzz/regressions/ as a regression test).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${AOVAL_FUZZ_SECONDS:-45}
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)"
bin=build/fuzz/tests/fuzz
work=build/fuzz/work
art=build/fuzz/artifacts
rm -rf "$work"
mkdir -p "$work" "$art"
shared=../shared/scenes

seed() {  # seed NAME FILES...: copies seeds into a fresh writable corpus folder
  local name=$1; shift
  mkdir -p "$work/$name"
  for f in "$@"; do [[ -f $f ]] && cp "$f" "$work/$name/" || true; done
}
seed manifest scenes/*.json scenes/hard/*.json tests/fuzz/corpus/manifest/*
seed gltf tests/fuzz/corpus/gltf/* $(find "$shared/gltf-invalid" -name '*.gltf' -o -name '*.glb' 2>/dev/null)
seed obj tests/fuzz/corpus/obj/*.obj
seed gbuffer tests/fuzz/corpus/gbuffer/*.exr

# Regression inputs found earlier must still pass, before the timed runs.
for h in manifest gltf obj gbuffer; do
  if compgen -G "tests/fuzz/regressions/$h/*" >/dev/null; then
    ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp "$bin/fuzz_$h" tests/fuzz/regressions/$h/*
  fi
done

# One harness per core at a time: each libFuzzer process is single-threaded, so on 2 cores two run
# side by side in the wall time of one, each still for its full AOVAL_FUZZ_SECONDS.
fuzz_one() {  # fuzz_one HARNESS: runs it, then prints its stats or its failure
  local h=$1
  if ! ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
      "$bin/fuzz_$h" "$work/$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -max_len=65536 \
      -artifact_prefix="$art/$h-" -print_final_stats=1 >"$work/$h.log" 2>&1; then
    echo "fuzz_$h FAILED; last lines of $work/$h.log:" >&2
    tail -40 "$work/$h.log" >&2
    return 1
  fi
  grep -E '^(stat::number_of_executed_units|stat::new_units_added)' "$work/$h.log" | sed "s/^/fuzz_$h: /" >&2 || true
}
status=0
parallel=$(nproc)
harnesses=(manifest gltf obj gbuffer)
for ((i = 0; i < ${#harnesses[@]}; i += parallel)); do
  pids=()
  for h in "${harnesses[@]:i:parallel}"; do
    echo "== fuzz_$h for ${seconds}s" >&2
    fuzz_one "$h" &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid" || status=1; done
done
exit $status
