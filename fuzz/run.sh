#!/usr/bin/env bash
# Fuzzes one reader for SECONDS with libFuzzer on stable Rust: the sanitizer-coverage
# instrumentation libFuzzer needs is given to rustc as -C flags (no nightly, no cargo-fuzz).
# New inputs go to fuzz/corpus/TARGET (committed); crashes to fuzz/artifacts/TARGET. With
# FUZZ_OUT set (CI's short pass), both go under that folder instead and the committed
# corpus is only read.
#   fuzz/run.sh assembly_toml|urdf|nurbs_json|package_file SECONDS [JOBS]
set -euo pipefail
cd "$(dirname "$0")"
target=$1
seconds=$2
jobs=${3:-1}
export RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table -Cllvm-args=-sanitizer-coverage-trace-compares"
# An explicit --target keeps the instrumentation off build scripts and proc macros.
host=$(rustc -vV | sed -n 's/^host: //p')
cargo build --release --quiet --target "$host" --bin "$target"
out=${FUZZ_OUT:-.}
mkdir -p "$out/corpus/$target" "$out/artifacts/$target"
inputs=("$out/corpus/$target")
if [ "$out" != . ]; then
    inputs+=("corpus/$target")
fi
inputs+=("seeds/$target")
# The real third-party URDFs beside the repository, when they are there, seed the URDF reader.
if [ "$target" = urdf ] && [ -d ../../shared/data ]; then
    inputs+=(../../shared/data/*/)
fi
parallel=()
if [ "$jobs" -gt 1 ]; then
    parallel=(-jobs="$jobs" -workers="$jobs")
fi
exec "target/$host/release/$target" -max_total_time="$seconds" -rss_limit_mb=4096 -timeout=20 \
    "${parallel[@]}" -print_final_stats=1 \
    -artifact_prefix="$out/artifacts/$target/" "${inputs[@]}"
