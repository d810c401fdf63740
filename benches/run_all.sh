#!/usr/bin/env bash
# Runs the whole benchmark suite and the peers (RTAMT 0.4.10, Reelay 25.0.0 from
# PyPI; mstlo 0.2.2 and SENTIL 0.3.1 from crates.io, benches/rust-peers) in
# one go, and prints etl's samples/s against theirs as ratios: `etl` is
# Monitor::step per sample (the online comparison), `etl-compiled` the same
# with the spec's steady pass compiled to Rust (`etlc rust`, benches/compiled.rs),
# `etl-batch` Monitor::step_batch over 256 samples per pass (ratios against RTAMT).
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
  rounds=3
  [ "$quick" = "--quick" ] && n=8000 && rounds=1
  echo
  echo "## Peers (same formulas, same samples, this run)"
  # etl's scalar formulas and the peers in turns, the best of each kept: this
  # VM's speed drifts by up to 1.5x over minutes, and a ratio of two figures
  # taken minutes apart in different phases would measure the drift.
  for round in $(seq "$rounds"); do
    echo "(round $round of $rounds)"
    cargo bench -q --bench suite -- peers $quick | grep '^etl' >> "$out"
    "$venv/bin/python" benches/peers.py "$n" | tee -a "$out"
  done
  echo
  echo "## etl / peer, samples/s"
  printf '%-14s %14s %14s %10s %14s %10s %14s %10s %14s %10s\n' formula etl rtamt ratio reelay ratio etl-compiled ratio etl-batch ratio
  for id in G50 'F20&G50' 'G30(p->F10q)' pU20q H50 'O20&H50' 'H30(p->O10q)' pS20q; do
    # The best of all runs of each (samples/s: the largest).
    best() { awk -v k1="$1" -v k2="$2" -v k3="$3" -v col="$4" '$1==k1 && $2==k2 && (k3=="" || $3==k3) && $col!="n/a" {if ($col+0 > m) m=$col+0; seen=1} END {if (seen) printf "%.0f", m; else print "n/a"}' "$out"; }
    etl=$(best etl "$id" "" 3)
    batch=$(best etl-batch "$id" "" 3)
    compiled=$(best etl-compiled "$id" "" 3)
    rt=$(best peer rtamt "$id" 4)
    rl=$(best peer reelay "$id" 4)
    ratio() { if [ "$2" = "n/a" ] || [ -z "$2" ]; then echo n/a; else awk -v a="$1" -v b="$2" 'BEGIN {printf "%.0fx", a / b}'; fi; }
    printf '%-14s %14s %14s %10s %14s %10s %14s %10s %14s %10s\n' "$id" "$etl" "$rt" "$(ratio "$etl" "$rt")" "$rl" "$(ratio "$etl" "$rl")" "$compiled" "$(ratio "$compiled" "$rt")" "$batch" "$(ratio "$batch" "$rt")"
  done
  grep '^peer' "$out" | awk '{print $2 " " $5}' | sort -u | sed 's/^/version: /'
fi

# The Rust peers: their own crate (not a workspace member, so the workspace's
# builds never compile them), etl measured in turns with them inside it.
echo
echo "## Rust peers (benches/rust-peers: mstlo, SENTIL; etl in turns with them, same samples)"
n=200000
rounds=3
[ "$quick" = "--quick" ] && n=8000 && rounds=1
cargo run -q --release --manifest-path benches/rust-peers/Cargo.toml --target-dir target/rust-peers -- "$n" "$rounds" | tee -a "$out"
echo
echo "## etl / Rust peer, samples/s (plain step against SENTIL and mstlo; early verdicts against mstlo's RoSI)"
printf '%-14s %12s %12s %8s %12s %8s %12s %12s %8s\n' formula etl sentil ratio mstlo ratio etl-early mstlo-rosi ratio
for id in G50 'F20&G50' 'G30(p->F10q)' pU20q H50 'O20&H50' 'H30(p->O10q)' pS20q; do
  get() { awk -v a="$1" -v b="$2" -v col="$3" '$1==a && $2==b {v=$col} END {print (v=="" ? "n/a" : v)}' "$out"; }
  plain=$(get etl-plain "$id" 3); early=$(get etl-early "$id" 3)
  sentil=$(awk -v id="$id" '$1=="rust-peer" && $2=="sentil" && $3==id {v=$4} END {print (v=="" ? "n/a" : v)}' "$out")
  mstlo=$(awk -v id="$id" '$1=="rust-peer" && $2=="mstlo" && $3==id {v=$4} END {print (v=="" ? "n/a" : v)}' "$out")
  rosi=$(awk -v id="$id" '$1=="rust-peer" && $2=="mstlo-rosi" && $3==id {v=$4} END {print (v=="" ? "n/a" : v)}' "$out")
  ratio() { if [ "$2" = "n/a" ] || [ -z "$2" ]; then echo n/a; else awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2fx", a / b}'; fi; }
  printf '%-14s %12s %12s %8s %12s %8s %12s %12s %8s\n' "$id" "$plain" "$sentil" "$(ratio "$plain" "$sentil")" "$mstlo" "$(ratio "$plain" "$mstlo")" "$early" "$rosi" "$(ratio "$early" "$rosi")"
done
grep -E '^(decided-at|final-value)' "$out" | tail -8
