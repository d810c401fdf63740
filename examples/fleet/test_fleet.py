"""The fleet example end to end: a small fleet made, scored on a local Ray
cluster of 2 CPUs, every row checked against ``etlc eval`` (ρ(0) bit for bit,
the first violation) and ``etlc explain`` (the witness frame).

Run by ``.ci/run`` in the venv of ``examples/fleet/requirements.txt`` with the
``etl`` package installed and ``ETLC`` naming the ``etlc`` binary; without
them the tests fail, they do not skip.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fleet  # noqa: E402


def etlc(*args):
    path = os.environ.get("ETLC")
    if not path or not os.path.exists(path):
        pytest.fail("set ETLC to the etlc binary (cargo build -p etlc; .ci/run does)")
    out = subprocess.run([path, *args], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.fixture(scope="module")
def scored(tmp_path_factory):
    import ray

    folder = tmp_path_factory.mktemp("fleet")
    assert fleet.main(["make", "-o", str(folder), "--episodes", "10", "--seed", "3"]) == 0
    out = folder / "scores.parquet"
    try:
        assert fleet.main(["score", str(folder), "-o", str(out), "--workers", "2", "--plot", str(folder / "s.png")]) == 0
        assert ray.cluster_resources().get("CPU") == 2
    finally:
        ray.shutdown()
    return folder, pd.read_parquet(out)


def test_every_row_is_what_etlc_says(scored, tmp_path):
    folder, frame = scored
    manifest, items = fleet.load_manifest(str(folder))
    assert len(items) == 10 and len(frame) == 2 * 5 + 8 * 6  # bikes: 5 specs, world: 6
    assert (folder / "s.png").stat().st_size > 10_000
    for item in items:
        spec = os.path.join(fleet.ROOT, manifest[item["fleet"]]["spec"])
        episode = os.path.splitext(os.path.basename(item["path"]))[0]
        npy = tmp_path / f"{item['fleet']}-{episode}.npy"
        np.save(npy, fleet.read_episode(item["path"]))
        csv = etlc("eval", spec, "--trace", str(npy), "--quiet").splitlines()
        names = csv[0].split(",")[1:]
        columns = np.array([[float(c) for c in line.split(",")[1:]] for line in csv[1:]], dtype=np.float32)
        witnesses = {
            e["spec"]: (e.get("witness") or {}).get("frame")
            for e in map(json.loads, etlc("explain", spec, "--trace", str(npy), "--json").splitlines())
        }
        rows = frame[(frame.fleet == item["fleet"]) & (frame.episode == episode)]
        assert sorted(rows.spec) == sorted(names)
        for row in rows.itertuples():
            values = columns[:, names.index(row.spec)]
            where = f"{item['fleet']} {episode} {row.spec}"
            assert row.frames == len(values) and row.rejected == 0, where
            assert np.float32(row.rho0).tobytes() == values[0].tobytes(), where
            violations = np.flatnonzero(values < 0)
            first = int(violations[0]) if len(violations) else None
            assert (None if pd.isna(row.first_violation) else row.first_violation) == first, where
            witness = None if pd.isna(row.witness_frame) else row.witness_frame
            assert witness == witnesses[row.spec], where


def test_a_rejected_frame_restarts_the_monitor_as_etlc_run_does(tmp_path):
    import etl

    spec = os.path.join(fleet.ROOT, "examples/bikes/visit.etl")
    z = np.load(os.path.join(fleet.ROOT, "examples/bikes/trace.npy"))[:80].copy()
    z[30] = np.nan
    path = tmp_path / "ep.parquet"
    fleet.write_episode(str(path), z, 40_000_000)
    rows = fleet.score_episode({"bikes": etl.compile(spec)}, "bikes", str(path))
    npy = tmp_path / "ep.npy"
    np.save(npy, z)
    csv = etlc("run", spec, "--trace", str(npy), "--quiet").splitlines()
    names = csv[0].split(",")[1:]
    for row in rows:
        assert row["rejected"] == 1 and row["frames"] == 80
        cells = [line.split(",")[1 + names.index(row["spec"])] for line in csv[1:]]
        assert np.float32(row["rho0"]).tobytes() == np.float32(cells[0]).tobytes()
        negative = [t for t, c in enumerate(cells) if c and float(c) < 0]
        assert row["first_violation"] == (negative[0] if negative else None)
