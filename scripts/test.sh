#!/usr/bin/env bash
# Runs every test: sets up (packages, peers, Release build) if needed, runs
# ctest on the Release build, then builds the suite with AddressSanitizer +
# UndefinedBehaviorSanitizer and runs the unit tests of core, io,
# pipeline and tessellate again (V2M_ASAN_MODULES="..." or "all" to choose),
# then fuzzes every reader for V2M_FUZZ_SECONDS (default 10) with libFuzzer
# (clang, ASan + UBSan; docs/fuzzing.md).
# Tests labelled `data` skip cleanly when their data is absent; `slow` tests
# run only in the Release pass.
#
#   scripts/test.sh             everything
#   scripts/test.sh --no-asan   without the sanitizer pass
#   scripts/test.sh --no-fuzz   without the fuzzing pass
#   scripts/test.sh -- ARGS     extra ctest arguments (e.g. -- -L core)
set -euo pipefail
cd "$(dirname "$0")/.."

asan=1
fuzz=1
ctest_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --no-asan) asan=0 ;;
    --no-fuzz) fuzz=0 ;;
    --) shift; ctest_args=("$@"); break ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

scripts/setup.sh --peers
jobs="$(nproc)"
echo "== Release tests"
ctest --test-dir build --output-on-failure -j "$jobs" "${ctest_args[@]}"

if [ "$asan" = 1 ]; then
  echo "== AddressSanitizer + UBSan tests"
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  if [ ! -f build-asan/build.ninja ]; then
    # -O1 -g1: line tables are all the sanitizers' stack traces need, and
    # they compile faster than -O2 -g (.ci/run has a 25-minute budget).
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DV2M_SANITIZE=ON \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DV2M_BUILD_BENCH=OFF >/dev/null
  fi
  # Built and run: the unit tests of the modules that parse files and own
  # the shared data structures (every reader's corrupt-input tests are
  # here), and of tessellate (index-heavy mesh code, cheap to build).
  # V2M_ASAN_MODULES=all sanitizes every module; a cold ASan build of all
  # of them does not fit the CI budget on 2 cores.
  modules="${V2M_ASAN_MODULES:-core io pipeline tessellate}"
  targets=()
  if [ "$modules" != all ]; then
    for m in $modules; do
      for t in src/v2m/"$m"/*_test.cc; do
        [ -e "$t" ] && targets+=(--target "v2m_${m}_$(basename "$t" .cc)")
      done
    done
  fi
  cmake --build build-asan -j "$jobs" "${targets[@]}" | grep -v "^ninja: no work to do" || true
  test "${PIPESTATUS[0]}" -eq 0
  labels=()
  [ "$modules" != all ] && labels=(-L "^($(echo $modules | tr ' ' '|'))\$")
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE slow "${labels[@]}" "${ctest_args[@]}"
fi

if [ "$fuzz" = 1 ]; then
  echo "== Fuzzing: every reader for ${V2M_FUZZ_SECONDS:-10} s (libFuzzer, ASan + UBSan)"
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  if [ ! -f build-fuzz/build.ninja ]; then
    cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DV2M_FUZZ=ON -DV2M_BUILD_TESTS=OFF -DV2M_BUILD_BENCH=OFF >/dev/null
  fi
  cmake -S . -B build-fuzz -DV2M_FUZZ_SECONDS="${V2M_FUZZ_SECONDS:-10}" >/dev/null
  cmake --build build-fuzz -j "$jobs" --target v2m_fuzzers | grep -v "^ninja: no work to do" || true
  test "${PIPESTATUS[0]}" -eq 0
  ctest --test-dir build-fuzz --output-on-failure -j "$jobs" -L fuzz "${ctest_args[@]}"
fi
