#!/usr/bin/env python3
"""A fleet's recorded episodes scored against ETL specs on Ray.

    python examples/fleet/fleet.py run target/fleet                 # make the fleet if absent, score it, plot it
    python examples/fleet/fleet.py make -o target/fleet             # 300 episodes, one Parquet file each
    python examples/fleet/fleet.py score target/fleet -o target/fleet/scores.parquet --plot target/fleet/scores.png
    python examples/fleet/fleet.py bench target/fleet               # episodes/s and frames/s: no Ray, 1 and 2 workers

Scoring is one Ray Data pipeline: the episodes' paths are a dataset, a pool of
actors (``--workers``) each holds the compiled tables and scores whole
episodes with the ``etl`` package, and the rows (fleet, episode, spec, ρ(0),
first violation t, witness frame) come back as one Parquet table. Without
``--address`` Ray starts a local cluster of ``--workers`` CPUs; with
``--address auto`` (or ``RAY_ADDRESS``) the same script runs on a cluster
started with ``ray start --head`` and ``ray start --address HEAD:6379``, the
episode files on storage every node can read.
"""

import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# Ray Data's per-run INFO lines drown the summary; set it to INFO to see them.
os.environ.setdefault("RAY_DATA_LOG_LEVEL", "ERROR")

# Which spec each fleet is scored against, its input, and where its episodes come from.
FLEETS = {
    "bikes": {"spec": "examples/bikes/visit.etl", "input": "z"},
    "world": {"spec": "examples/world/tasks_l2.etl", "input": "z"},
}
# The planner's world: places (centres of the mosaic's photos) a rollout may head for.
PLACES = [(160, 160), (480, 160), (800, 160), (160, 480), (480, 480), (800, 480)]
# Episodes per call of a Ray worker.
BATCH = 16
COLUMNS = ["fleet", "episode", "spec", "frames", "rejected", "rho0", "first_violation", "witness_frame"]


# ---------------------------------------------------------------- episodes


def write_episode(path, z, period_ns):
    """One episode as Parquet: ``t``, ``log_time_ns`` and the input ``z`` as a
    fixed-size-list column (one embedding per row)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    z = np.ascontiguousarray(z, dtype=np.float32)
    n, dims = z.shape
    column = pa.FixedSizeListArray.from_arrays(pa.array(z.ravel()), dims)
    t = np.arange(n, dtype=np.int64)
    table = pa.table({"t": t, "log_time_ns": t * period_ns, "z": column})
    pq.write_table(table, path)


def read_episode(path, input_name="z"):
    """The ``(frames, dims)`` float32 array of an episode file (Parquet or .npy),
    without a copy where Arrow's layout allows."""
    if path.endswith(".npy"):
        return np.load(path)
    import pyarrow.parquet as pq

    # ParquetFile without threads: a tenth of read_table's time on files this
    # small (its dataset layer and thread pool cost more than the read).
    with pq.ParquetFile(path) as f:
        column = f.read(columns=[input_name], use_threads=False).column(input_name).combine_chunks()
    dims = column.type.list_size
    return column.flatten().to_numpy(zero_copy_only=False).reshape(-1, dims)


def world_grid():
    w = np.load(os.path.join(ROOT, "examples/world/world.npz"))
    return w["grid"], w["meta"]


def observe(grid, meta, p):
    """The view at position ``p``: the grid's views bilinearly interpolated and
    unit-normalised, as etl-plan's ``GridWorld::observe`` computes it."""
    rows, cols, _ = grid.shape
    x0, y0, step = float(meta[0]), float(meta[1]), float(meta[2])
    gx = (np.clip(p[0], x0, x0 + step * (cols - 1)) - x0) / step
    gy = (np.clip(p[1], y0, y0 + step * (rows - 1)) - y0) / step
    c0, r0 = min(int(gx), cols - 2), min(int(gy), rows - 2)
    fx, fy = gx - c0, gy - r0
    top = grid[r0, c0] + (grid[r0, c0 + 1] - grid[r0, c0]) * fx
    bottom = grid[r0 + 1, c0] + (grid[r0 + 1, c0 + 1] - grid[r0 + 1, c0]) * fx
    z = top + (bottom - top) * fy
    return (z / np.linalg.norm(z)).astype(np.float32)


def world_rollout(grid, meta, rng, frames=60):
    """A camera robot in the planner's world (examples/world): from a random
    start it heads for two random places in turn, its steps (at most the
    world's speed, 3 grid steps) noisy."""
    rows, cols, _ = grid.shape
    x0, y0, step = float(meta[0]), float(meta[1]), float(meta[2])
    lo, hi = np.array([x0, y0]), np.array([x0 + step * (cols - 1), y0 + step * (rows - 1)])
    speed, noise = 3 * step, rng.uniform(0.1, 1.0)
    p = rng.uniform(lo, hi)
    goals = [np.array(PLACES[i], dtype=float) for i in rng.choice(len(PLACES), 2, replace=False)]
    views = []
    for k in range(frames):
        goal = goals[0] if k < frames // 2 else goals[1]
        heading = goal - p
        heading = heading / max(np.linalg.norm(heading), speed) + noise * rng.normal(size=2)
        p = np.clip(p + np.clip(heading, -1, 1) * speed, lo, hi)
        views.append(observe(grid, meta, p))
    return np.stack(views)


def bikes_episode(trace, rng):
    """A ride down the bikes video's street: a contiguous part of the real
    trace (at least 60 frames, from a random start)."""
    start = int(rng.integers(0, trace.shape[0] - 60))
    stop = int(rng.integers(start + 60, trace.shape[0] + 1))
    return trace[start:stop]


def cmd_make(args):
    rng = np.random.default_rng(args.seed)
    os.makedirs(args.out, exist_ok=True)
    trace = np.load(os.path.join(ROOT, "examples/bikes/trace.npy"))
    grid, meta = world_grid()
    counts = {"bikes": args.episodes // 5, "world": args.episodes - args.episodes // 5}
    manifest = {}
    for fleet, n in counts.items():
        folder = os.path.join(args.out, fleet)
        os.makedirs(folder, exist_ok=True)
        paths = []
        for e in range(n):
            if fleet == "bikes":
                z, period = bikes_episode(trace, rng), 40_000_000
            else:
                z, period = world_rollout(grid, meta, rng), 100_000_000
            path = os.path.join(folder, f"ep{e:04d}.parquet")
            write_episode(path, z, period)
            paths.append(os.path.relpath(path, args.out))
        manifest[fleet] = {**FLEETS[fleet], "episodes": paths}
    with open(os.path.join(args.out, "fleet.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    total = sum(len(m["episodes"]) for m in manifest.values())
    print(f"wrote {total} episodes ({', '.join(f'{k}: {v}' for k, v in counts.items())}) in {args.out}")


# ---------------------------------------------------------------- scoring


def score_episode(tables, fleet, path, input_name="z"):
    """The rows for one episode: per spec, ρ(0), the first t with ρ(t) < 0 and
    the frame that decides ρ(0) (the monitor's own witness). A frame the
    monitor rejects is missing, as `etlc run` treats one: the monitor restarts."""
    import etl

    table = tables[fleet]
    z = read_episode(path, input_name)
    monitor = etl.Monitor(table, witnesses=True)
    specs = table.specs
    rho0 = {s: None for s in specs}
    witness = {s: None for s in specs}
    first_violation = {s: None for s in specs}
    rejected, base = 0, 0

    def take(verdicts, base):
        for v in verdicts:
            t = base + v.t
            if t == 0:
                rho0[v.spec], witness[v.spec] = v.rho, v.witness_frame
            if v.rho < 0 and first_violation[v.spec] is None:
                first_violation[v.spec] = t

    for k, frame in enumerate(z):
        try:
            take(monitor.step(frame), base)
        except etl.FrameError:
            rejected += 1
            take(monitor.finish(), base)
            monitor.reset()
            base = k + 1
    take(monitor.finish(), base)
    episode = os.path.splitext(os.path.basename(path))[0]
    return [
        {
            "fleet": fleet,
            "episode": episode,
            "spec": s,
            "frames": len(z),
            "rejected": rejected,
            "rho0": np.nan if rho0[s] is None else rho0[s],
            "first_violation": first_violation[s],
            "witness_frame": None if rho0[s] is None else witness[s],
        }
        for s in specs
    ]


class Scorer:
    """A Ray Data actor: compiles the fleets' specs once (the spec files and
    their targets must be where every node can read them, as the episodes
    are), then scores episodes."""

    def __init__(self, specs):
        import etl

        self.tables = {fleet: etl.compile(path) for fleet, path in specs.items()}

    def __call__(self, batch):
        """A batch of episodes (columns fleet, path, input) → their rows, as columns."""
        rows = [
            r
            for fleet, path, name in zip(batch["fleet"], batch["path"], batch["input"])
            for r in score_episode(self.tables, str(fleet), str(path), str(name))
        ]
        return {c: [r[c] for r in rows] for c in COLUMNS}


def load_manifest(folder):
    with open(os.path.join(folder, "fleet.json")) as f:
        manifest = json.load(f)
    items = [
        {"fleet": fleet, "path": os.path.join(os.path.abspath(folder), p), "input": m["input"]}
        for fleet, m in manifest.items()
        for p in m["episodes"]
    ]
    return manifest, items


def spec_paths(manifest):
    """``{fleet: spec path}``, each compiled here first so a bad spec fails
    before any worker starts (etl.SpecError: the rendered diagnostic)."""
    import etl

    specs = {fleet: os.path.join(ROOT, m["spec"]) for fleet, m in manifest.items()}
    for path in specs.values():
        etl.compile(path)
    return specs


def start_ray(workers, address=None):
    """Joins the cluster at ``address``, or starts a local one of ``workers`` CPUs."""
    import logging

    import ray

    if ray.is_initialized():
        return
    if __name__ != "__main__":
        # Imported (by a test, a notebook): ship this module's code by value,
        # as Ray does for a script, so no worker needs it on its path.
        ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    quiet = dict(logging_level=logging.ERROR, log_to_driver=False)
    if address:
        ray.init(address=address, **quiet)
    else:
        ray.init(num_cpus=workers, include_dashboard=False, **quiet)
    logging.getLogger("ray.data").setLevel(logging.WARNING)
    ray.data.DataContext.get_current().enable_progress_bars = False


def score_on_ray(items, specs, workers, address=None):
    """Scores ``items`` on Ray Data with a pool of ``workers`` actors; returns a
    pandas DataFrame with one row per episode and spec."""
    import pandas as pd
    import ray

    start_ray(workers, address)
    ds = ray.data.from_items(items, override_num_blocks=max(1, min(len(items), 8 * workers)))
    pool = ray.data.ActorPoolStrategy(size=workers)
    # Batches of episodes, not one call per episode: Ray Data's cost per call
    # is a fair part of an episode's.
    scored = ds.map_batches(
        Scorer, fn_constructor_args=(specs,), batch_size=BATCH, batch_format="numpy", compute=pool, num_cpus=1
    )
    frame = scored.to_pandas()
    if not len(frame):
        return pd.DataFrame(columns=COLUMNS)
    frame = frame[COLUMNS].astype({"first_violation": "Int64", "witness_frame": "Int64"})
    return frame.sort_values(["fleet", "episode", "spec"], ignore_index=True)


def summary(frame):
    lines = [f"{'fleet':6} {'spec':14} {'episodes':>8} {'satisfied':>9} {'mean ρ(0)':>10} {'min ρ(0)':>9} {'median 1st violation':>21}"]
    for (fleet, spec), g in frame.groupby(["fleet", "spec"], sort=True):
        ok = (g["rho0"] > 0).mean() * 100
        first = g["first_violation"].dropna()
        median = f"t = {int(first.median())}" if len(first) else "never"
        lines.append(
            f"{fleet:6} {spec:14} {len(g):>8} {ok:>8.0f}% {g['rho0'].mean():>10.4f} {g['rho0'].min():>9.4f} {median:>21}"
        )
    return "\n".join(lines)


def plot(frame, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = list(frame.groupby(["fleet", "spec"], sort=True))
    cols = 4
    rows = (len(groups) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.4 * rows), squeeze=False)
    for ax, ((fleet, spec), g) in zip(axes.flat, groups):
        rho = g["rho0"].dropna().to_numpy()
        bins = np.linspace(min(rho.min(), 0), max(rho.max(), 0), 31)
        ax.hist(rho[rho >= 0], bins=bins, color="#3a7d44", label="satisfied")
        ax.hist(rho[rho < 0], bins=bins, color="#c0392b", label="violated")
        ax.axvline(0, color="black", lw=0.8)
        ax.set_title(f"{fleet}: {spec}", fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(groups) :]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.supxlabel("ρ(0) per episode")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def cmd_score(args):
    manifest, items = load_manifest(args.fleet)
    specs = spec_paths(manifest)
    start = time.perf_counter()
    frame = score_on_ray(items, specs, args.workers, args.address)
    took = time.perf_counter() - start
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    frame.to_parquet(args.out, index=False)
    frames = int(frame.drop_duplicates(["fleet", "episode"])["frames"].sum())
    print(summary(frame))
    print(
        f"\n{len(items)} episodes, {frames} frames, {len(frame)} rows in {took:.1f} s "
        f"on {args.workers} worker(s) (Ray start-up included); wrote {args.out}"
    )
    if args.plot:
        plot(frame, args.plot)
        print(f"wrote {args.plot}")


def cmd_run(args):
    """The whole job: the fleet made (unless the folder has one), scored, plotted."""
    if not os.path.exists(os.path.join(args.fleet, "fleet.json")):
        cmd_make(argparse.Namespace(out=args.fleet, episodes=300, seed=0))
    out = os.path.join(args.fleet, "scores.parquet")
    cmd_score(argparse.Namespace(fleet=args.fleet, out=out, plot=os.path.join(args.fleet, "scores.png"), workers=args.workers, address=args.address))


def cmd_bench(args):
    """Episodes/s and frames/s: one process without Ray, then Ray Data with 1
    and 2 workers, on the fleet repeated ``--scale`` times (the same files
    re-read: the page cache holds them)."""
    manifest, items = load_manifest(args.fleet)
    items = items * args.scale
    specs = spec_paths(manifest)
    frames = sum(len(read_episode(i["path"], i["input"])) for i in items)
    scorer = Scorer(specs)
    start = time.perf_counter()
    for k in range(0, len(items), BATCH):
        batch = items[k : k + BATCH]
        scorer({c: [i[c] for i in batch] for c in ("fleet", "path", "input")})
    plain = time.perf_counter() - start
    results = [("one process, no Ray", plain)]
    for workers in args.workers:
        import ray

        start_ray(workers)
        score_on_ray(items[: 2 * workers], specs, workers)  # the cluster warm, the code shipped
        best = None
        for _ in range(args.repeats):
            start = time.perf_counter()
            score_on_ray(items, specs, workers)
            took = time.perf_counter() - start
            best = took if best is None else min(best, took)
        ray.shutdown()
        results.append((f"Ray Data, {workers} worker(s)", best))
    if args.etlc:
        results.append(("etlc run, one trace", etlc_run_time(args.etlc, manifest, items)))
    print(f"{len(items)} episodes, {frames} frames; Ray: best of {args.repeats}, each run starting its actor pool")
    print(f"{'':24} {'episodes/s':>11} {'frames/s':>11} {'µs/frame':>9} {'vs one process':>15}")
    for name, took in results:
        print(f"{name:24} {len(items) / took:>11.0f} {frames / took:>11.0f} {took / frames * 1e6:>9.2f} {plain / took:>14.2f}×")


def etlc_run_time(etlc, manifest, items):
    """Seconds for ``etlc run`` over each fleet's episodes as one trace (one
    process, no per-episode cost, CSV to /dev/null): the monitor's own pace."""
    import subprocess
    import tempfile

    total = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for fleet, m in manifest.items():
            z = np.concatenate([read_episode(i["path"], i["input"]) for i in items if i["fleet"] == fleet])
            trace = os.path.join(tmp, f"{fleet}.npy")
            np.save(trace, z)
            start = time.perf_counter()
            subprocess.run([etlc, "run", os.path.join(ROOT, m["spec"]), "--trace", trace, "--quiet"], check=True, stdout=subprocess.DEVNULL)
            total += time.perf_counter() - start
    return total


def main(argv=None):
    parser = argparse.ArgumentParser(prog="fleet.py", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="make the fleet in FOLDER (unless it is there), score it on Ray, plot the scores")
    p.add_argument("fleet", help="the folder: fleet.json and the episodes; scores.parquet and scores.png go there")
    p.add_argument("--workers", type=int, default=2, help="Ray actors scoring episodes (default 2)")
    p.add_argument("--address", default=os.environ.get("RAY_ADDRESS"), help="a running cluster (`auto`); default: start one")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("make", help="write the fleet: episodes from the bikes trace and the planner's world")
    p.add_argument("-o", "--out", required=True)
    p.add_argument("--episodes", type=int, default=300)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_make)
    p = sub.add_parser("score", help="score every episode on Ray; a Parquet table, a summary, a plot")
    p.add_argument("fleet", help="a folder written by `make` (its fleet.json)")
    p.add_argument("-o", "--out", required=True, help="the scores, .parquet")
    p.add_argument("--plot", help="ρ(0)'s distribution per spec, .png")
    p.add_argument("--workers", type=int, default=2, help="Ray actors scoring episodes (default 2)")
    p.add_argument("--address", default=os.environ.get("RAY_ADDRESS"), help="a running cluster (`auto`); default: start one")
    p.set_defaults(func=cmd_score)
    p = sub.add_parser("bench", help="throughput without Ray and on 1 and 2 workers")
    p.add_argument("fleet")
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--scale", type=int, default=1, help="score the fleet this many times over (default 1)")
    p.add_argument("--etlc", help="an etlc binary (release): also time `etlc run` on the same frames")
    p.set_defaults(func=cmd_bench)
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except (ValueError, FileNotFoundError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
