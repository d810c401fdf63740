#!/usr/bin/env bash
# `etlc run` streams: its peak memory must not grow with the trace. Runs the
# release etlc on scalar traces of 10k and 10M frames and on 1280-float
# embedding traces of 10k and 100k frames (numpy-generated, ~600 MB in
# $DIR), and prints peak RSS and wall time of each. Needs numpy
# (ETL_PYTHON, as for the encoder tests) and GNU time.
#
#   ETL_PYTHON=target/ci-python/bin/python benches/run_memory.sh
set -euo pipefail
cd "$(dirname "$0")/.."
python="${ETL_PYTHON:-python3}"
dir="${DIR:-target/run-memory}"
mkdir -p "$dir"
cargo build -q --release -p etlc
etlc="$PWD/target/release/etlc"
"$python" - "$dir" <<'PY'
import sys, numpy as np
d = sys.argv[1]
rng = np.random.default_rng(1)
for n in [10_000, 10_000_000]:
    np.save(f"{d}/scalar_{n}.npy", rng.standard_normal(n).astype(np.float32))
for n in [10_000, 100_000]:
    x = rng.standard_normal((n, 1280)).astype(np.float32)
    np.save(f"{d}/emb_{n}.npy", x / np.linalg.norm(x, axis=1, keepdims=True))
t = rng.standard_normal(1280).astype(np.float32)
np.save(f"{d}/goal.npy", t / np.linalg.norm(t))
PY
cat > "$dir/scalar.etl" <<'ETL'
input x: f32
spec safe = G[0, 50] (x < 4)
spec reach = F[0, 20] (x > 1) && G[0, 50] (x > -4)
ETL
cat > "$dir/emb.etl" <<'ETL'
metric cos
input z: f32[1280] normalized
target goal = "goal.npy"
spec near = F[0, 30] (dist(z, goal) <= 0.9)
spec away = G[0, 10] (dist(z, goal) > 0.2)
ETL
echo "| trace | frames | peak RSS | seconds |"
echo "|---|---|---|---|"
for run in "scalar 10000" "scalar 10000000" "emb 10000" "emb 100000"; do
  set -- $run
  /usr/bin/time -f "| $1 | $2 | %M KB | %e |" "$etlc" run "$dir/$1.etl" --trace "$dir/$1_$2.npy" --quiet > /dev/null
done 2>&1
