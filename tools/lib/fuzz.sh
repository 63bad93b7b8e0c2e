# Shell helpers of tools/fuzz and tools/fuzz-campaign (sourced, from the
# project's root): the libFuzzer build and the sanitizer options both use.
# fuzz_targets TARGET...: sets srcs to tests/fuzz/TARGET.c of each (every
# tests/fuzz/fuzz_*.c when none is named).
fuzz_targets() {
  srcs=()
  if [ $# -gt 0 ]; then
    local t
    for t in "$@"; do
      [ -f "tests/fuzz/$t.c" ] ||
        { echo "${0##*/}: no fuzz target '$t' (tests/fuzz/$t.c)" >&2; exit 2; }
      srcs+=("tests/fuzz/$t.c")
    done
  else
    srcs=(tests/fuzz/fuzz_*.c)
  fi
}
# fuzz_build: builds every target with clang into build-fuzz (-DFP_FUZZ=ON:
# fuzzer coverage, ASan and UBSan) and exports the sanitizer options.
fuzz_build() {
  # Warnings are not errors here: clang warns where gcc (the -Werror build)
  # does not, e.g. -Wdouble-promotion on NAN, which is a float constant.
  CC=clang cmake -S . -B build-fuzz -DFP_FUZZ=ON -DWERROR=OFF \
        -DCMAKE_BUILD_TYPE=RelWithDebInfo >build-fuzz.cmake.log 2>&1 ||
    { cat build-fuzz.cmake.log >&2; exit 1; }
  mv build-fuzz.cmake.log build-fuzz/cmake.log
  cmake --build build-fuzz --target fuzz -j"$(nproc)" >build-fuzz/build.log 2>&1 ||
    { tail -40 build-fuzz/build.log >&2; exit 1; }
  # A small quarantine keeps the leak checks cheap: libFuzzer runs one after
  # every input that left memory allocated (libconfig's syntax-error leak,
  # lsan.supp), and each scans the heap; with the default 256 MB the mission
  # target runs about 3 times slower.
  export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:quarantine_size_mb=16
  export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
}
# fuzz_inputs TARGET: sets inputs to every committed input of TARGET, the
# corpus tests/fuzz/corpus/TARGET/ and the regressions
# tests/fuzz/regressions/TARGET/, in name order.
fuzz_inputs() {
  inputs=()
  local d f
  for d in "tests/fuzz/corpus/$1" "tests/fuzz/regressions/$1"; do
    [ -d "$d" ] || continue
    for f in "$d"/*; do [ -f "$f" ] && inputs+=("$f"); done
  done
}
