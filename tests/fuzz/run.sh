#!/usr/bin/env bash
# Build the libFuzzer target with clang and fuzz the model loader and the expression
# parser.  New inputs go to a scratch corpus (not the repository's seeds).
#   tests/fuzz/run.sh [SECONDS]      (default 600)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-600}
out=${BUILD:-build}/fuzz
mkdir -p "$out/corpus"
clang -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -fopenmp -D_POSIX_C_SOURCE=200809L -Iinclude -I. tests/fuzz/fuzz_loader.c \
    src/base/*.c src/model/*.c src/mech/*.c src/solve/*.c src/stats/*.c src/io/*.c -llapacke -llapack -lblas -lyaml -lm -o "$out/fuzz_loader"
# -max_len: room for the corpus's limit cases (65537 aliases take 197 KB) and for inputs
# beyond the nesting, anchor and alias limits, which libFuzzer would otherwise never
# grow to (its default is the largest seed, or 4 KB)
"$out/fuzz_loader" -dict=tests/fuzz/yaml.dict -max_total_time="$seconds" -timeout=10 \
    -max_len=262144 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$out/" \
    "$out/corpus" tests/fuzz/corpus examples tests/data/invalid
