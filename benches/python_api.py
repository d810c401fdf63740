#!/usr/bin/env python3
"""Samples/s from Python: the `etl` package (`Monitor.step` per sample, and
`Monitor.run` on the whole array) against RTAMT's online monitor (`update`)
and mstlo-python's (`Monitor.update`, delayed quantitative semantics), on the
suite's scalar formulas and the samples of benches/peers.py, in turns, best of
three. Run by `bash benches/python_api.sh`, which makes the venv.

Prints one line per measurement: `py <tool> <formula-id> <samples/s|n/a>`.
RTAMT takes past-time formulas online, so the future ones go through its
`pastify()`; mstlo has no past operators.
"""

import sys
import time

import numpy as np

import etl
from peers import rtamt_rate  # the suite's RTAMT measurement, on the same samples

N = int(sys.argv[1]) if len(sys.argv) > 1 else 20000

# id: (etl, rtamt, mstlo or None)
FORMULAS = {
    "G50": ("G[0, 50] (p > 0)", "always[0,50] (p > 0)", "G[0, 50](p > 0)"),
    "F20&G50": (
        "F[0, 20] (p > 0) && G[0, 50] (q > 0)",
        "(eventually[0,20] (p > 0)) and (always[0,50] (q > 0))",
        "F[0, 20](p > 0) && G[0, 50](q > 0)",
    ),
    "G30(p->F10q)": (
        "G[0, 30] ((p > 0) -> F[0, 10] (q > 0))",
        "always[0,30] ((p > 0) -> (eventually[0,10] (q > 0)))",
        "G[0, 30]((p > 0) -> F[0, 10](q > 0))",
    ),
    "pU20q": ("(p > 0) U[0, 20] (q > 0)", "(p > 0) until[0,20] (q > 0)", "(p > 0) U[0, 20] (q > 0)"),
    "H50": ("H[0, 50] (p > 0)", "historically[0,50] (p > 0)", None),
    "O20&H50": (
        "O[0, 20] (p > 0) && H[0, 50] (q > 0)",
        "(once[0,20] (p > 0)) and (historically[0,50] (q > 0))",
        None,
    ),
    "H30(p->O10q)": (
        "H[0, 30] ((p > 0) -> O[0, 10] (q > 0))",
        "historically[0,30] ((p > 0) -> (once[0,10] (q > 0)))",
        None,
    ),
    "pS20q": ("(p > 0) S[0, 20] (q > 0)", "(p > 0) since[0,20] (q > 0)", None),
}


def samples(n):
    """benches/peers.py's samples, as an `(n, 2)` float32 array."""
    from peers import samples as rows

    return np.array([(p, q) for _, p, q in rows(n)], dtype=np.float32)


def etl_step(formula, frames):
    # Rows as Python lists, as the peers get them (a numpy row works too).
    monitor = etl.Monitor(etl.compile(f"input p: f32\ninput q: f32\nspec s = {formula}"))
    rows = frames.tolist()
    start = time.perf_counter()
    for row in rows:
        for v in monitor.step(row):
            v.lo
    return len(rows) / (time.perf_counter() - start)


def etl_run(formula, frames):
    monitor = etl.Monitor(etl.compile(f"input p: f32\ninput q: f32\nspec s = {formula}"))
    start = time.perf_counter()
    monitor.run(frames)
    return len(frames) / (time.perf_counter() - start)


def mstlo_update(formula, frames):
    import mstlo_python as mstlo

    monitor = mstlo.Monitor(mstlo.parse_formula(formula), semantics="DelayedQuantitative")
    names = [s for s in ("p", "q") if f"{s} >" in formula]
    rows = frames.tolist()
    start = time.perf_counter()
    for i, row in enumerate(rows):
        for name in names:
            monitor.update(name, row[0 if name == "p" else 1], float(i))
    return len(rows) / (time.perf_counter() - start)


def main():
    frames = samples(N)
    for fid, (ours, rt, ms) in FORMULAS.items():
        # In turns, the best of three of each: the VM's speed drifts.
        best = {"etl-step": 0.0, "etl-run": 0.0, "rtamt": 0.0, "mstlo": 0.0}
        for _ in range(3):
            best["etl-step"] = max(best["etl-step"], etl_step(ours, frames))
            best["etl-run"] = max(best["etl-run"], etl_run(ours, frames))
            best["rtamt"] = max(best["rtamt"], rtamt_rate(rt, N // 4))
            if ms:
                best["mstlo"] = max(best["mstlo"], mstlo_update(ms, frames))
        for tool, rate in best.items():
            shown = f"{rate:.0f}" if rate else "n/a"
            print(f"py {tool} {fid} {shown}", flush=True)


if __name__ == "__main__":
    main()
