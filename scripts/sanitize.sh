#!/usr/bin/env bash
# The test suite's fast tier under AddressSanitizer and UndefinedBehaviorSanitizer: builds
# build-asan (-DVOXMATCH_SANITIZE=ON: every target instrumented, -O1, assertions on) and runs
# `ctest -L fast` there. Any sanitizer report aborts the test that triggered it, so the run
# passes only when it is clean. Usage: scripts/sanitize.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-asan}
cmake -S . -B "$build" -DVOXMATCH_SANITIZE=ON -DVOXMATCH_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j"$(nproc)" --target voxmatch_tests voxmatch_ssl_tests voxmatch_cli voxmatch_ssl_cli
# Leaks that third-party libraries keep on purpose are suppressed (tests/sanitizers/lsan.supp).
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export LSAN_OPTIONS=suppressions=$PWD/tests/sanitizers/lsan.supp
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left out: the two Ceres GradientChecker tests. ASan reports a heap overflow inside Ceres'
# own GradientChecker::ProbeResults (Debian's uninstrumented libceres), not in voxmatch code;
# the residuals they check are covered by the normal build's run of the same tests.
# install_consumer builds a separate project against an installed copy: not instrumented.
ctest --test-dir "$build" -L fast --output-on-failure -j"$(nproc)" \
  -E '^(Residuals\.DerivativesMatchNumericOnes|Residuals\.DriftingCostsAndThePriorMatchNumericDerivatives|install_consumer)$'
