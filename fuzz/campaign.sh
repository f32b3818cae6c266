#!/bin/sh
# The recorded fuzz campaign of docs/robustness.md: each TARGET:SECONDS pair runs once, on one
# core (-jobs=1 -workers=1), for at most SECONDS, against the corpus in corpus/TARGET, and appends
# one line to campaign.log: target, seconds asked, executions, exec/s, corpus files and bytes, and
# the crash artifact if libFuzzer stopped on one.
# Usage: fuzz/campaign.sh json_stack:800 table_load:1000 ...
cd "$(dirname "$0")"
for pair in "$@"; do
  t=${pair%%:*}; secs=${pair##*:}
  mkdir -p corpus/$t
  before=$(ls artifacts/$t 2>/dev/null | wc -l)
  RUSTC_BOOTSTRAP=1 cargo fuzz run $t corpus/$t -- -jobs=1 -workers=1 -max_total_time=$secs \
    -print_final_stats=1 > /tmp/campaign-$t.out 2>&1
  [ -f fuzz-0.log ] && cat fuzz-0.log >> /tmp/campaign-$t.out && rm -f fuzz-0.log
  execs=$(grep -h "stat::number_of_executed_units" /tmp/campaign-$t.out | tail -1 | awk '{print $2}')
  rate=$(grep -h "stat::average_exec_per_sec" /tmp/campaign-$t.out | tail -1 | awk '{print $2}')
  files=$(ls corpus/$t | wc -l); bytes=$(du -sb corpus/$t | awk '{print $1}')
  after=$(ls artifacts/$t 2>/dev/null | wc -l)
  crash=none; [ "$after" -gt "$before" ] && crash=$(ls -t artifacts/$t | head -1)
  echo "$(date -u +%FT%TZ) $t secs=$secs execs=$execs exec_per_s=$rate corpus_files=$files corpus_bytes=$bytes crash=$crash" >> campaign.log
done
