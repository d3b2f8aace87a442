#!/bin/sh
# Runs one fuzz target for SECONDS (default 600) over its corpus in target/fuzz-corpus/
# (made by seed.sh), at the lowest priority, with a per-input timeout (a hang is a crash) and
# a memory limit; crashes go to target/fuzz-artifacts/<target>/. The log is
# target/fuzz-logs/<target>.log. Builds the target first (release, debug assertions, no
# sanitizer: the readers are safe Rust) unless FUZZ_BIN_DIR names a folder of built targets.
#   fuzz/run.sh osim 600
set -eu
cd "$(dirname "$0")/.."
T=$1
SECONDS_=${2:-600}
ROOT=$(pwd)
BIN=${FUZZ_BIN_DIR:-fuzz/target/x86_64-unknown-linux-gnu/release}
if [ -z "${FUZZ_BIN_DIR:-}" ]; then
  RUSTC_BOOTSTRAP=1 nice -n 19 cargo fuzz build -O -a -s none "$T"
fi
mkdir -p "target/fuzz-artifacts/$T" target/fuzz-logs "target/fuzz-corpus/$T"
nice -n 19 "$BIN/$T" \
  -max_total_time="$SECONDS_" -timeout=10 -rss_limit_mb=2048 -max_len=262144 \
  -print_final_stats=1 -artifact_prefix="$ROOT/target/fuzz-artifacts/$T/" \
  "$ROOT/target/fuzz-corpus/$T" \
  > "target/fuzz-logs/$T.log" 2>&1 || { echo "$T: failed, see target/fuzz-logs/$T.log"; exit 1; }
echo "$T: $(grep -E '^Done' "target/fuzz-logs/$T.log")"
echo "$T: corpus $(ls "target/fuzz-corpus/$T" | wc -l) files, $(du -sh "target/fuzz-corpus/$T" | cut -f1)"
