#!/bin/sh
# The recorded fuzz campaign of docs/robustness.md. Build first (RUSTC_BOOTSTRAP=1 cargo fuzz
# build: release, debug assertions, AddressSanitizer, cfg(fuzzing)); then each TARGET:SECONDS
# pair runs the built binary once, on one core (-jobs=1 -workers=1), for at most SECONDS, on the
# corpus in corpus/TARGET, and appends one line to campaign.log: target, seconds asked,
# executions, exec/s, corpus files and bytes, and the crash artifact if libFuzzer stopped on one.
# (The binaries run directly, not through `cargo fuzz run`, so that editing the sources during a
# campaign does not rebuild them between targets.)
# Usage: fuzz/campaign.sh json_stack:800 table_load:800 ...
cd "$(dirname "$0")"
bin=target/x86_64-unknown-linux-gnu/release
for pair in "$@"; do
  t=${pair%%:*}; secs=${pair##*:}
  mkdir -p corpus/$t artifacts/$t
  before=$(ls artifacts/$t | wc -l)
  ASAN_OPTIONS=detect_odr_violation=0 $bin/$t -artifact_prefix=artifacts/$t/ -jobs=1 -workers=1 \
    -max_total_time=$secs -print_final_stats=1 corpus/$t > /tmp/campaign-$t.out 2>&1
  [ -f fuzz-0.log ] && cat fuzz-0.log >> /tmp/campaign-$t.out && rm -f fuzz-0.log
  execs=$(grep -h "stat::number_of_executed_units" /tmp/campaign-$t.out | tail -1 | awk '{print $2}')
  rate=$(grep -h "stat::average_exec_per_sec" /tmp/campaign-$t.out | tail -1 | awk '{print $2}')
  files=$(ls corpus/$t | wc -l); bytes=$(du -sb corpus/$t | awk '{print $1}')
  after=$(ls artifacts/$t | wc -l)
  crash=none; [ "$after" -gt "$before" ] && crash=$(ls -t artifacts/$t | head -1)
  echo "$(date -u +%FT%TZ) $t secs=$secs execs=$execs exec_per_s=$rate corpus_files=$files corpus_bytes=$bytes crash=$crash" >> campaign.log
done
