#!/bin/sh
# The recorded fuzz campaign of docs/robustness.md. Build first (RUSTC_BOOTSTRAP=1 cargo fuzz
# build: release, debug assertions, AddressSanitizer, cfg(fuzzing)); then each TARGET:SECONDS
# pair runs the built binary once, in-process on one core, for at most SECONDS, on the
# corpus in corpus/TARGET, and appends one line to campaign.log: target, seconds asked,
# executions, exec/s, corpus files and bytes, and the crash artifact if libFuzzer stopped on one.
# Several campaign.sh may run at once (one per core): each run writes only its own output file.
# (The binaries run directly, not through `cargo fuzz run`, so that editing the sources during a
# campaign does not rebuild them between targets.)
# Usage: fuzz/campaign.sh json_stack:800 table_load:800 ...
cd "$(dirname "$0")"
# FUZZ_BIN: another build's binaries (e.g. one built with CARGO_TARGET_DIR=target-next, so a
# campaign on the current binaries can go on meanwhile).
bin=${FUZZ_BIN:-target/x86_64-unknown-linux-gnu/release}
# The commit the binaries were built from: after the build, git rev-parse --short HEAD > $bin/BUILD_COMMIT.
build=$(cat $bin/BUILD_COMMIT 2>/dev/null || echo unknown)
for pair in "$@"; do
  t=${pair%%:*}; secs=${pair##*:}
  mkdir -p corpus/$t artifacts/$t
  before=$(ls artifacts/$t | wc -l)
  ASAN_OPTIONS=detect_odr_violation=0 $bin/$t -artifact_prefix=artifacts/$t/ \
    -max_total_time=$secs -print_final_stats=1 corpus/$t > /tmp/campaign-$t-$$.out 2>&1
  execs=$(grep -h "stat::number_of_executed_units" /tmp/campaign-$t-$$.out | tail -1 | awk '{print $2}')
  rate=$(grep -h "stat::average_exec_per_sec" /tmp/campaign-$t-$$.out | tail -1 | awk '{print $2}')
  files=$(ls corpus/$t | wc -l); bytes=$(du -sb corpus/$t | awk '{print $1}')
  after=$(ls artifacts/$t | wc -l)
  crash=none; [ "$after" -gt "$before" ] && crash=$(ls -t artifacts/$t | head -1)
  echo "$(date -u +%FT%TZ) $t build=$build secs=$secs execs=$execs exec_per_s=$rate corpus_files=$files corpus_bytes=$bytes crash=$crash" >> campaign.log
done
