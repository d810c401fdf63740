#!/usr/bin/env bash
# Runs the whole benchmark suite and the peers (RTAMT 0.4.10, Reelay 25.0.0) in
# one go, and prints etl's samples/s against theirs as ratios: `etl` is
# Monitor::step per sample (the online comparison), `etl-batch` is
# Monitor::step_batch over 256 samples per pass (its ratio is against RTAMT).
#   bash benches/run_all.sh           # full
#   bash benches/run_all.sh --quick   # short, noisy
set -euo pipefail
cd "$(dirname "$0")/.."
quick="${1:-}"
venv=target/peers-venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q rtamt==0.4.10 reelay==25.0.0
fi
out=target/bench-report.txt
cargo bench --bench suite -- $quick | tee "$out"
if [ -n "$(command -v python3)" ]; then
  n=200000
  [ "$quick" = "--quick" ] && n=8000
  echo
  echo "## Peers (same formulas, same samples, this run)"
  "$venv/bin/python" benches/peers.py "$n" | tee -a "$out"
  echo
  echo "## etl / peer, samples/s"
  printf '%-14s %14s %14s %10s %14s %10s %14s %10s\n' formula etl rtamt ratio reelay ratio etl-batch ratio
  for id in G50 'F20&G50' 'G30(p->F10q)' pU20q H50 'O20&H50' 'H30(p->O10q)' pS20q; do
    etl=$(awk -v id="$id" '$1=="etl" && $2==id {print $3}' "$out")
    batch=$(awk -v id="$id" '$1=="etl-batch" && $2==id {print $3}' "$out")
    rt=$(awk -v id="$id" '$1=="peer" && $2=="rtamt" && $3==id {print $4}' "$out")
    rl=$(awk -v id="$id" '$1=="peer" && $2=="reelay" && $3==id {print $4}' "$out")
    ratio() { if [ "$2" = "n/a" ] || [ -z "$2" ]; then echo n/a; else awk -v a="$1" -v b="$2" 'BEGIN {printf "%.0fx", a / b}'; fi; }
    printf '%-14s %14s %14s %10s %14s %10s %14s %10s\n' "$id" "$etl" "$rt" "$(ratio "$etl" "$rt")" "$rl" "$(ratio "$etl" "$rl")" "$batch" "$(ratio "$batch" "$rt")"
  done
  grep '^peer' "$out" | awk '{print $2 " " $5}' | sort -u | sed 's/^/version: /'
fi
