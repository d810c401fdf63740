"""The `etl` package against the command line and the reference evaluator.

Run from the repository: ``pytest etl-python/tests`` (with the package
installed: ``pip install ./etl-python``). ``ETLC`` names the ``etlc`` binary to
compare with (default ``target/release/etlc``, then ``target/debug/etlc``); the
tests that need it fail, not skip, without it.
"""

import os
import resource
import subprocess
from pathlib import Path

import numpy as np
import pytest

import etl

ROOT = Path(__file__).resolve().parents[2]
BIKES = ROOT / "examples" / "bikes"


def etlc() -> str:
    if os.environ.get("ETLC"):
        return os.environ["ETLC"]
    for profile in ("release", "debug"):
        path = ROOT / "target" / profile / "etlc"
        if path.exists():
            return str(path)
    raise AssertionError("no etlc binary: build it (cargo build -p etlc) or set ETLC")


def etlc_run(spec: Path, trace: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [etlc(), "run", str(spec), "--trace", str(trace), *extra], capture_output=True, text=True, check=True
    )


def test_the_bikes_trace_gives_etlc_runs_values_bit_for_bit():
    table = etl.compile(str(BIKES / "visit.etl"))
    trace = np.load(BIKES / "trace.npy")
    got = etl.Monitor(table).run(trace)
    lines = etlc_run(BIKES / "visit.etl", BIKES / "trace.npy").stdout.splitlines()
    header = lines[0].split(",")
    assert header[1:] == table.specs
    want = np.array([[float(x) for x in line.split(",")[1:]] for line in lines[1:]], dtype=np.float32)
    assert want.shape == (len(trace), len(table.specs))
    for k, spec in enumerate(table.specs):
        assert got[spec].dtype == np.float32
        # etlc prints the shortest decimal that reads back as the same f32.
        assert np.array_equal(got[spec].view(np.uint32), want[:, k].view(np.uint32)), spec


def test_the_monitor_equals_the_reference_evaluator():
    trace = np.load(BIKES / "trace.npy")
    table = etl.compile(str(BIKES / "visit.etl"))
    ran = etl.Monitor(table).run(trace)
    evaluated = etl.evaluate(str(BIKES / "visit.etl"), trace)
    for spec in table.specs:
        assert np.array_equal(ran[spec].view(np.uint32), evaluated[spec].view(np.uint32)), spec


def test_early_verdicts_are_the_command_lines():
    table = etl.compile(str(BIKES / "visit.etl"))
    trace = np.load(BIKES / "trace.npy")
    monitor = etl.Monitor(table, early=True)
    got = []
    for frame in trace:
        for v in monitor.step(frame):
            if not v.is_final:
                got.append((v.frame, v.spec, v.t, np.float32(v.lo), np.float32(v.hi)))
    err = etlc_run(BIKES / "visit.etl", BIKES / "trace.npy", "--early").stderr.splitlines()
    assert err[0].startswith("early verdicts")
    want = []
    for line in err[1:]:
        fields = line.split(",")
        if len(fields) != 6:
            continue  # the summary after the verdicts
        frame, spec, t, lo, hi, _ = fields
        want.append((int(frame), spec, int(t), np.float32(lo), np.float32(hi)))
    assert got and got == want


def test_a_table_round_trips_through_its_bytes_and_a_file(tmp_path):
    table = etl.compile("input x: f32\nspec s = G[0, 2] (x > 0)\nspec u = F[0, 1] (x < -1)")
    path = tmp_path / "s.etlm"
    table.save(path)
    again = etl.Table.load(path)
    assert again.to_bytes() == table.to_bytes() == path.read_bytes()
    assert etl.Table.from_bytes(table.to_bytes()).specs == ["s", "u"]
    assert again.delays == [2, 1] and again.frame_len == 1
    assert "spec `s`" in again.dump()


def test_run_steps_and_finish_agree():
    table = etl.compile("input x: f32\nspec s = G[0, 2] (x > 0)")
    trace = np.array([1.0, 2.0, -1.0, 3.0], dtype=np.float32)
    assert etl.Monitor(table).run(trace)["s"].tolist() == [-1.0, -1.0, -1.0, 3.0]
    monitor = etl.Monitor(table)
    finals = [v for x in trace for v in monitor.step([x])] + monitor.finish()
    assert [(v.t, v.rho) for v in finals] == [(0, -1.0), (1, -1.0), (2, -1.0), (3, 3.0)]
    monitor.reset()
    assert monitor.step([5.0]) == [] and monitor.stats == (1, 0)


def test_witnesses_name_a_frame():
    table = etl.compile("input x: f32\nspec s = G[0, 2] (x > 0)")
    monitor = etl.Monitor(table, witnesses=True)
    verdicts = [v for x in [1.0, 2.0, -1.0, 3.0] for v in monitor.step([x])] + monitor.finish()
    assert [v.witness_frame for v in verdicts] == [2, 2, 2, 3]


def test_a_spec_error_is_the_rendered_diagnostic():
    with pytest.raises(etl.SpecError) as e:
        etl.compile("input x: f32\nspec s = G[0, 2] (y > 0)")
    assert "unknown scalar input `y`" in str(e.value) and "<spec>:2:19" in str(e.value)


def test_bad_inputs_raise_and_are_counted():
    table = etl.compile("input x: f32\ninput y: f32\nspec s = G[0, 2] ((x > 0) && (y < 1))")
    monitor = etl.Monitor(table)
    with pytest.raises(etl.FrameError):
        monitor.step([1.0])
    with pytest.raises(etl.FrameError):
        monitor.step([float("nan"), 1.0])
    with pytest.raises(ValueError):
        monitor.step("not floats")
    assert monitor.stats == (0, 2)
    with pytest.raises(etl.FrameError):
        monitor.run(np.zeros(3, dtype=np.float32))
    with pytest.raises(etl.TableError):
        etl.Table.from_bytes(b"\x00" * 16)
    with pytest.raises(OSError):
        etl.Table.load("/nonexistent/table.etlm")


def test_a_million_steps_hold_no_memory():
    table = etl.compile("input x: f32\nspec s = G[0, 50] (x > 0)")
    monitor = etl.Monitor(table, early=True)
    frame = np.zeros(1, dtype=np.float32)

    def rss_kib() -> int:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    for i in range(100_000):
        frame[0] = (i % 7) - 3
        monitor.step(frame)
    before = rss_kib()
    for i in range(1_000_000):
        frame[0] = (i % 7) - 3
        monitor.step(frame)
    assert monitor.stats == (1_100_000, 0)
    # The peak resident size grew by less than 2 MiB over a million steps.
    assert rss_kib() - before < 2048


def test_a_trace_can_be_given_by_input_name():
    table = etl.compile(str(BIKES / "visit.etl"))
    trace = np.load(BIKES / "trace.npy")
    by_name = etl.Monitor(table).run({"z": trace})
    whole = etl.Monitor(table).run(trace)
    assert all(np.array_equal(by_name[s], whole[s]) for s in table.specs)
    spec = "input p: f32\ninput q: f32\nspec s = (p > 0) U[0, 3] (q > 0)"
    p, q = np.linspace(-1, 1, 40, dtype=np.float32), np.cos(np.arange(40, dtype=np.float32))
    stacked = etl.Monitor(etl.compile(spec)).run(np.stack([p, q], axis=1))["s"]
    assert np.array_equal(etl.Monitor(etl.compile(spec)).run({"q": q, "p": p})["s"], stacked)
    assert np.array_equal(etl.evaluate(spec, {"p": p, "q": q})["s"], stacked)
    with pytest.raises(ValueError, match="no array for input `q`"):
        etl.Monitor(etl.compile(spec)).run({"p": p})
    with pytest.raises(ValueError, match="no input `r`"):
        etl.Monitor(etl.compile(spec)).run({"p": p, "q": q, "r": q})
    with pytest.raises(ValueError, match="rows"):
        etl.Monitor(etl.compile(spec)).run({"p": p, "q": q[:10]})


def test_an_explanation_ends_at_the_monitors_witness():
    spec = "input x: f32\nspec s = G[0, 2] (x > 0)\nspec u = F[0, 1] (x > 2)"
    trace = np.array([1.0, 2.0, -1.0, 3.0], dtype=np.float32)
    one = etl.explain(spec, trace, t=1, spec="s")
    assert one["spec"] == "s" and one["verdict"] == "violated" and one["rho"] == -1.0
    assert one["witness"]["frame"] == 2 and one["witness"]["robustness"] == one["rho"]
    assert "witness: x" in one["text"] and "at frame 2" in one["text"]
    monitor = etl.Monitor(etl.compile(spec), witnesses=True)
    verdicts = [v for x in trace for v in monitor.step([x])] + monitor.finish()
    by_time = {(v.spec, v.t): v.witness_frame for v in verdicts}
    assert by_time[("s", 1)] == one["witness"]["frame"]
    both = etl.explain(spec, trace, t=0)
    assert [e["spec"] for e in both] == ["s", "u"]
    with pytest.raises(ValueError, match="no spec"):
        etl.explain(spec, trace, spec="nope")
    two = "input p: f32\ninput q: f32\nspec s = G[0, 1] (p > 0)"
    for call in (etl.explain, etl.evaluate):
        with pytest.raises(etl.FrameError, match="not whole frames"):
            call(two, np.zeros(3, dtype=np.float32))


def test_calibrate_is_etlc_calibrate(tmp_path):
    rng = np.random.default_rng(7)
    target = np.zeros(8, dtype=np.float32)
    positives = rng.normal(0, 0.1, (300, 8)).astype(np.float32)
    negatives = rng.normal(1.0, 0.1, (200, 8)).astype(np.float32)
    for name, array in [("t", target), ("p", positives), ("n", negatives)]:
        np.save(tmp_path / f"{name}.npy", array)
    ours = etl.calibrate(target, positives, negatives=negatives, alpha=0.1, output=tmp_path / "ours.json")
    subprocess.run(
        [etlc(), "calibrate", "--target", str(tmp_path / "t.npy"), "--positives", str(tmp_path / "p.npy"),
         "--negatives", str(tmp_path / "n.npy"), "--alpha", "0.1", "-o", str(tmp_path / "theirs.json")],
        check=True, capture_output=True,
    )
    import json

    theirs = json.loads((tmp_path / "theirs.json").read_text())
    for key in ("epsilon", "alpha", "metric", "mode", "n_positives", "n_negatives", "target_sha256", "data_sha256"):
        assert ours[key] == theirs[key], key
    assert json.loads((tmp_path / "ours.json").read_text()) == ours
    # The spec reads it as a threshold.
    np.save(tmp_path / "goal.npy", target)
    spec = tmp_path / "s.etl"
    spec.write_text('input z: f32[8]\ntarget goal = "goal.npy"\nspec near = dist(z, goal) <= calibrated("ours.json")\n')
    assert etl.compile(str(spec)).specs == ["near"]
    with pytest.raises(ValueError, match="unknown metric"):
        etl.calibrate(target, positives, metric="nope")


def test_inputs_and_intervals():
    table = etl.compile("input p: f32\ninput z: f32[3]\nspec s = G[0, 3] (p > 0)")
    assert table.inputs == [("p", []), ("z", [3])]
    monitor = etl.Monitor(table, early=True)
    monitor.step([1.0, 0.0, 0.0, 1.0])
    lo, hi = monitor.interval("s", 0)
    assert lo <= 1.0 <= hi and hi == 1.0
    monitor.step([-2.0, 0.0, 0.0, 1.0])
    assert monitor.interval("s", 0)[1] == -2.0  # violated before its window closes
    assert monitor.interval("s", 5) is None
    assert etl.Monitor(table).interval("s", 0) is None  # no early verdicts
    with pytest.raises(ValueError, match="no spec"):
        monitor.interval("nope", 0)


def test_the_layout_fingerprint_is_the_one_etlc_dump_prints():
    table = etl.compile(str(BIKES / "visit.etl"))
    dump = subprocess.run([etlc(), "dump", str(BIKES / "visit.etl")], capture_output=True, text=True, check=True)
    assert f"layout fingerprint {table.layout_fingerprint:#010x}" in dump.stdout
    # Another input name, the same shape: another layout.
    other = "input y: f32[1280] normalized\ntarget t = \"taxi.npy\"\nspec s = dist(y, t) <= 0.25"
    assert table.layout_fingerprint != etl.compile(other, dir=str(BIKES)).layout_fingerprint


def test_the_transport_payloads_mirror_the_rust_types():
    import ctypes

    from etl.transport import FLAGS, FrameHeader, VerdictRecord, frames_service

    assert (ctypes.sizeof(FrameHeader), ctypes.sizeof(VerdictRecord)) == (32, 48)
    assert (FrameHeader.type_name(), VerdictRecord.type_name()) == ("EtlFrameHeader", "EtlVerdict")
    assert frames_service() == "etl/frames"
    table = etl.compile("input x: f32\nspec a = x > 1\nspec s = G[0, 2] (x > 0)")
    comparisons = {n: table.comparison(n) for n in range(64) if table.comparison(n)}
    assert sorted(comparisons.values()) == ["x >= 0", "x >= 1"]
    node = next(n for n, text in comparisons.items() if text == "x >= 0")
    record = VerdictRecord(spec=1, flags=FLAGS["FINAL"] | FLAGS["VIOLATED"] | FLAGS["WITNESS"], t=4, frame=6)
    record.lo = record.hi = -1.0
    record.witness_frame, record.witness_node = 5, node
    assert record.describe(table) == {
        "kind": "final",
        "spec": "s",
        "t": 4,
        "frame": 6,
        "lo": -1.0,
        "hi": -1.0,
        "witness_frame": 5,
        "witness": "x >= 0",
    }
    early = VerdictRecord(spec=0, flags=FLAGS["EARLY"] | FLAGS["SATISFIED"])
    assert early.kind() == "early" and early.witness() is None and early.describe()["spec"] == 0
