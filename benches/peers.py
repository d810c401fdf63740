#!/usr/bin/env python3
"""Samples/s of RTAMT (discrete-time online monitor, `update` per sample) and
Reelay (discrete timed monitor, robustness) on the suite's scalar formulas.
Run by benches/run_all.sh, which prints the ratios against etl in the same run.

Prints one line per measurement: `peer <tool> <formula-id> <samples/s|n/a> <version>`.
RTAMT's online monitor takes past-time formulas, so future formulas go through
its `pastify()` (the same delay an etl monitor has); Reelay is past-time only.
"""

import sys
import time

N = int(sys.argv[1]) if len(sys.argv) > 1 else 20000

# id: (rtamt formula, reelay pattern or None)
FORMULAS = {
    "G50": ("always[0,50] (p > 0)", None),
    "F20&G50": ("(eventually[0,20] (p > 0)) and (always[0,50] (q > 0))", None),
    "G30(p->F10q)": ("always[0,30] ((p > 0) -> (eventually[0,10] (q > 0)))", None),
    "pU20q": ("(p > 0) until[0,20] (q > 0)", None),
    "H50": ("historically[0,50] (p > 0)", "historically[0:50]{p > 0}"),
    "O20&H50": ("(once[0,20] (p > 0)) and (historically[0,50] (q > 0))", "once[0:20]{p > 0} and historically[0:50]{q > 0}"),
    "H30(p->O10q)": ("historically[0,30] ((p > 0) -> (once[0,10] (q > 0)))", "historically[0:30]({p > 0} -> once[0:10]{q > 0})"),
    "pS20q": ("(p > 0) since[0,20] (q > 0)", "{p > 0} since[0:20] {q > 0}"),
}


def samples(n):
    for i in range(n):
        yield i, ((i * 7919) % 1000) / 500.0 - 1.0, ((i * 104729) % 1000) / 500.0 - 1.0


def rtamt_rate(formula, n):
    import rtamt

    spec = rtamt.StlDiscreteTimeOnlineSpecification()
    spec.declare_var("p", "float")
    spec.declare_var("q", "float")
    spec.spec = formula
    spec.parse()
    spec.pastify()
    start = time.perf_counter()
    for i, p, q in samples(n):
        spec.update(i, [("p", p), ("q", q)])
    return n / (time.perf_counter() - start)


def reelay_rate(pattern, n):
    import reelay

    m = reelay.discrete_timed_monitor(pattern=pattern, semantics="robustness")
    start = time.perf_counter()
    for _, p, q in samples(n):
        m.update({"p": p, "q": q})
    return n / (time.perf_counter() - start)


def main():
    from importlib.metadata import version

    versions = {"rtamt": version("rtamt"), "reelay": version("reelay")}
    # Best of three runs, as the etl suite takes the best of its runs: noise
    # on a shared machine only ever adds time.
    best = lambda rate, *args: max(rate(*args) for _ in range(3))
    for fid, (rt, rl) in FORMULAS.items():
        print(f"peer rtamt {fid} {best(rtamt_rate, rt, N // 4):.0f} {versions['rtamt']}", flush=True)
        rate = f"{best(reelay_rate, rl, N):.0f}" if rl else "n/a"
        print(f"peer reelay {fid} {rate} {versions['reelay']}", flush=True)


if __name__ == "__main__":
    main()
