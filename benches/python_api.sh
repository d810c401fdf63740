#!/usr/bin/env bash
# The Python APIs side by side (benches/python_api.py): the etl package built
# from this checkout, RTAMT 0.4.10 and mstlo-python 0.2.2 from PyPI, in a venv
# of their own; prints samples/s and etl's ratios.
#   bash benches/python_api.sh [samples]
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/python-api-venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q numpy==2.4.6 rtamt==0.4.10 mstlo-python==0.2.2
fi
"$venv/bin/pip" install -q ./etl-python
out=target/python-api.txt
"$venv/bin/python" benches/python_api.py "${1:-20000}" | tee "$out"
echo
printf '%-14s %12s %12s %12s %12s %10s %10s\n' formula etl-step etl-run rtamt mstlo 'step/rtamt' 'step/mstlo'
for id in G50 'F20&G50' 'G30(p->F10q)' pU20q H50 'O20&H50' 'H30(p->O10q)' pS20q; do
  get() { awk -v t="$1" -v id="$id" '$1=="py" && $2==t && $3==id {print $4}' "$out"; }
  step=$(get etl-step); run=$(get etl-run); rt=$(get rtamt); ms=$(get mstlo)
  ratio() { if [ "$2" = "n/a" ] || [ -z "$2" ]; then echo n/a; else awk -v a="$1" -v b="$2" 'BEGIN {printf "%.1fx", a / b}'; fi; }
  printf '%-14s %12s %12s %12s %12s %10s %10s\n' "$id" "$step" "$run" "$rt" "$ms" "$(ratio "$step" "$rt")" "$(ratio "$step" "$ms")"
done
