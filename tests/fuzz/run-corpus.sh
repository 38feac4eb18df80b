#!/usr/bin/env bash
# Replay the fuzz corpus (tests/fuzz/corpus, the examples and the invalid models) through
# the loader fuzz target under AddressSanitizer + UndefinedBehaviorSanitizer, without
# libFuzzer: a regression test CI can run with gcc or clang.
#   tests/fuzz/run-corpus.sh          (from anywhere; CC=clang to choose the compiler)
set -euo pipefail
cd "$(dirname "$0")/../.."
cc=${CC:-cc}
out=${BUILD:-build}/fuzz
mkdir -p "$out"
"$cc" -std=c11 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all \
    -fno-omit-frame-pointer -fopenmp -D_POSIX_C_SOURCE=200809L -Iinclude -I. \
    tests/fuzz/driver.c tests/fuzz/fuzz_loader.c src/base/*.c src/model/*.c src/mech/*.c src/solve/*.c src/stats/*.c src/io/*.c \
    -llapacke -llapack -lblas -lyaml -lm -o "$out/replay"
shopt -s nullglob
files=(tests/fuzz/corpus/* examples/*.yaml tests/data/invalid/*/model.yaml)
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$out/replay" "${files[@]}"
