#!/bin/sh
# Runs one target for SECONDS (default 60) on one core and prints libFuzzer's final counts.
# Usage: fuzz/run.sh TARGET [SECONDS] [extra libFuzzer flags]
set -e
cd "$(dirname "$0")"
t=$1; secs=${2:-60}; shift; [ $# -gt 0 ] && shift
mkdir -p corpus/$t
RUSTC_BOOTSTRAP=1 cargo fuzz run $t corpus/$t -- -jobs=1 -workers=1 -max_total_time=$secs -print_final_stats=1 "$@" 2>&1 |
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|panicked at|SUMMARY|Test unit written" -A1
