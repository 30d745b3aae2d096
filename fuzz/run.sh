#!/usr/bin/env bash
# Builds and runs every fuzz target (or the ones named) for SECONDS each, one
# after another, and prints the executions and coverage of each.
#
#   fuzz/run.sh [SECONDS_PER_TARGET] [TARGET...]     (default 60 s, all targets)
#   FUZZ_RUNS=1000000 fuzz/run.sh 0 params_parse     (a number of runs instead)
#
# Needs the nightly toolchain and cargo-fuzz (`cargo +nightly install
# cargo-fuzz --locked`). New inputs go to fuzz/corpus/TARGET (seeded from
# fuzz/seeds/TARGET and the shipped scenarios and assets), crashes to
# fuzz/artifacts/TARGET, libFuzzer's output to fuzz/logs/TARGET.log.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-60}
shift || true
all=(scenario_parse params_parse controller_parse scenario_resolve short_run)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$HOME/.cache/maglev-target-fuzz}

# The shipped files each target starts from (beside fuzz/seeds/TARGET).
shipped() {
    case $1 in
        scenario_parse | scenario_resolve | short_run) ls ../scenarios/*.toml ;;
        params_parse) ls ../assets/params/*.toml ;;
        controller_parse) ls ../assets/controllers/*.toml ;;
    esac
}

# Safe Rust (no unsafe in the crates fuzzed): no sanitizer, but debug
# assertions and overflow checks on, as in `cargo test`.
flags=(-O -a -s none)
cargo +nightly fuzz build "${flags[@]}"
# Time-limited runs fork a child that libFuzzer restarts past a crash, a
# timeout or an out-of-memory, so one finding does not end the campaign
# (each is saved in artifacts/TARGET); a number of runs is one process that
# stops at the first.
limit=(-max_total_time="$secs" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
[ -z "${FUZZ_RUNS:-}" ] || limit=(-runs="$FUZZ_RUNS")
mkdir -p logs
summary=()
status=0
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t" "seeds/$t"
    before=$(ls "artifacts/$t" | wc -l)
    seeds=$(mktemp -d)
    cp $(shipped "$t") "seeds/$t"/* "$seeds"/ 2>/dev/null || true
    echo "== $t: ${limit[*]}"
    if cargo +nightly fuzz run "${flags[@]}" "$t" "corpus/$t" "$seeds" -- \
        "${limit[@]}" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
        -dict=dict/maglev.dict -print_final_stats=1 >"logs/$t.log" 2>&1; then
        verdict=ok
    else
        verdict="FAILED (see fuzz/logs/$t.log, input in fuzz/artifacts/$t)"
        status=1
    fi
    rm -rf "$seeds"
    # One process ends with its stats; a fork run's lines start `#EXECS: cov:`.
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$' | tail -1 || true)
    [ -n "$execs" ] || execs=$(grep -oE '^#[0-9]+: cov:' "logs/$t.log" | tr -dc '0-9\n' | tail -1 || true)
    found=$(($(ls "artifacts/$t" | wc -l) - before))
    if [ "$found" -gt 0 ]; then
        verdict="$found new finding(s) in fuzz/artifacts/$t"
        status=1
    fi
    cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "logs/$t.log" | tail -1 || true)
    summary+=("$(printf '%-18s execs %-10s %-22s %s' "$t" "${execs:-?}" "${cov:-cov: ?}" "$verdict")")
done
printf '%s\n' "${summary[@]}"
exit $status
