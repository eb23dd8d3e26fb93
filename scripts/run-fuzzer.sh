#!/usr/bin/env bash
# Runs one libFuzzer target for a while: scripts/run-fuzzer.sh BUILD/bin/fuzz_FORMAT SECONDS
# The corpus lives beside the build (BUILD/corpus-FORMAT) and grows from run to run; it is seeded
# with the valid files of that format from tests/data and tests/data/io and with the broken ones
# from tests/data/malformed. Exits non-zero when the fuzzer finds a crash, leak, timeout or
# sanitizer report; the input that triggered it is saved in BUILD/fuzz-artifacts-FORMAT/.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 FUZZER_BINARY SECONDS" >&2
  exit 2
fi
binary=$1
seconds=$2
root=$(cd "$(dirname "$0")/.." && pwd)
name=$(basename "$binary")
format=${name#fuzz_}
build=$(cd "$(dirname "$binary")/.." && pwd)
corpus="$build/corpus-$format"
artifacts="$build/fuzz-artifacts-$format"
mkdir -p "$corpus" "$artifacts"

shopt -s nullglob nocaseglob
for seed in "$root"/tests/data/*."$format" "$root"/tests/data/io/*."$format" \
            "$root"/tests/data/malformed/*."$format"; do
  cp -n "$seed" "$corpus/" 2>/dev/null || true
done
shopt -u nullglob nocaseglob

echo "== $name: ${seconds}s, corpus $corpus ($(ls "$corpus" | wc -l) files)"
"$binary" "$corpus" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=10 \
  -artifact_prefix="$artifacts/" -print_final_stats=1
