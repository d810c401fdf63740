"""Robot logs in: an MCAP log the test writes from the bikes video's frames (as a
camera driver would, raw and PNG-compressed), encoded by ``encode.py mcap``, read
back by ROS 2's decoder and scored by ``etlc`` as the ``.npy`` trace is.

Run by ``.ci/run`` in the encoder's venv, with ``ETLC`` naming the ``etlc``
binary (``cargo build -p etlc``); without either the tests fail, they do not skip.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ENCODER = os.path.dirname(HERE)
ROOT = os.path.dirname(os.path.dirname(ENCODER))
sys.path.insert(0, ENCODER)

from etl_encode import image, rosbag  # noqa: E402

FRAMES = 24
START_NS = 1_765_000_000_000_000_000  # a log recorded in December 2025
PERIOD_NS = 40_000_000  # the bikes video's 25 fps, the spec's `rate 25 Hz`
IMAGE_MSGDEF = """std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
"""
COMPRESSED_MSGDEF = IMAGE_MSGDEF.replace(
    """uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data""",
    """string format
uint8[] data""",
)


def etlc():
    path = os.environ.get("ETLC")
    if not path or not os.path.exists(path):
        pytest.fail("set ETLC to the etlc binary (cargo build -p etlc; .ci/run does)")
    return path


def bikes_frames():
    return list(image.video_frames(image.bundled_video("bikes"), 0, FRAMES))


def write_camera_log(path, frames, drop=(), compressed=True):
    """A camera driver's log: each frame as a bgr8 ``Image`` on /camera/image_raw
    and (if ``compressed``) a PNG ``CompressedImage`` on /camera/image/compressed,
    25 Hz, frames ``drop`` left out; a CPU-temperature topic beside them."""
    import cv2
    from mcap_ros2.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f)
        raw = w.register_msgdef("sensor_msgs/msg/Image", IMAGE_MSGDEF)
        png = w.register_msgdef("sensor_msgs/msg/CompressedImage", COMPRESSED_MSGDEF)
        temp = w.register_msgdef("std_msgs/msg/Float32", "float32 data")
        for t, rgb in enumerate(frames):
            if t in drop:
                continue
            ns = START_NS + t * PERIOD_NS
            header = {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": "camera"}
            bgr = np.ascontiguousarray(rgb[:, :, ::-1])
            h, wd = bgr.shape[:2]
            message = {"header": header, "height": h, "width": wd, "encoding": "bgr8", "is_bigendian": 0}
            message.update(step=wd * 3, data=bgr.tobytes())
            w.write_message("/camera/image_raw", raw, message, log_time=ns, sequence=t)
            if compressed:
                ok, encoded = cv2.imencode(".png", bgr)
                assert ok
                message = {"header": header, "format": "png", "data": encoded.tobytes()}
                w.write_message("/camera/image/compressed", png, message, log_time=ns, sequence=t)
            w.write_message("/cpu/temperature", temp, {"data": 40.0 + t}, log_time=ns + 1, sequence=t)
        w.finish()


def encode(*args):
    out = subprocess.run([sys.executable, os.path.join(ENCODER, "encode.py"), *args], capture_output=True, text=True)
    return out.returncode, out.stderr


def run_etlc(*args):
    out = subprocess.run([etlc(), *args], capture_output=True, text=True)
    return out.returncode, out.stdout, out.stderr


@pytest.fixture(scope="module")
def frames():
    return bikes_frames()


def test_a_camera_log_becomes_embeddings_beside_its_images(tmp_path, frames):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    log = tmp_path / "camera.mcap"
    write_camera_log(log, frames)
    # Two image topics: the encoder asks which.
    code, err = encode("mcap", str(log), "-o", str(tmp_path / "x.npy"))
    assert code == 1 and "2 image topics" in err and "--topic" in err, err

    npy = tmp_path / "raw.npy"
    code, err = encode("mcap", str(log), "--topic", "/camera/image_raw", "-o", str(npy))
    assert code == 0, err
    assert "24 frames over 0.92 s: median gap 40.0 ms (25.00 Hz)" in err, err
    trace = np.load(npy)
    committed = np.load(os.path.join(ROOT, "examples/bikes/trace.npy"))[:FRAMES]
    assert trace.shape == (FRAMES, 1280)
    # The same frames as the committed trace (re-encoded: within 1e-3, as tests/encoder.rs allows).
    assert np.abs(trace - committed).max() < 1e-3

    # As .npz the trace keeps its frames' log times (and etlc reads the input's array).
    npz = tmp_path / "raw.npz"
    code, err = encode("mcap", str(log), "--topic", "/camera/image_raw", "-o", str(npz))
    assert code == 0, err
    with np.load(npz) as f:
        assert np.array_equal(f["z"], trace)
        assert f["log_time_ns"].tolist() == [START_NS + t * PERIOD_NS for t in range(FRAMES)]

    # PNG is lossless: the compressed topic gives the same embeddings, bit for bit.
    out = tmp_path / "camera+etl.mcap"
    code, err = encode("mcap", str(log), "--topic", "/camera/image/compressed", "-o", str(out))
    assert code == 0, err
    with open(out, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        topics = {c.topic: c for c in reader.get_summary().channels.values()}
        assert set(topics) == {"/camera/image_raw", "/camera/image/compressed", "/cpu/temperature", "/etl/z"}
        got, times = [], []
        for schema, channel, message, decoded in reader.iter_decoded_messages(topics=["/etl/z"]):
            assert schema.name == "std_msgs/msg/Float32MultiArray"
            assert [(d.label, d.size, d.stride) for d in decoded.layout.dim] == [("dims", 1280, 1280)]
            got.append(np.asarray(decoded.data, dtype=np.float32))
            times.append(message.log_time)
        counts = reader.get_summary().statistics.channel_message_counts
    assert np.array_equal(np.stack(got), trace)
    assert times == [START_NS + t * PERIOD_NS for t in range(FRAMES)]
    # Every message of the log is still there.
    assert sorted(counts.values()) == [FRAMES] * 4

    # etlc scores the log as it scores the .npy, bit for bit.
    spec = os.path.join(ROOT, "examples/bikes/visit.etl")
    code, from_log, err = run_etlc("run", spec, "--trace", str(out))
    assert code == 0, err
    code, from_npy, _ = run_etlc("run", spec, "--trace", str(npy))
    assert code == 0 and from_log == from_npy
    assert len(from_log.splitlines()) == 1 + FRAMES


def test_frames_the_camera_dropped_are_missing_at_the_specs_rate(tmp_path, frames):
    log = tmp_path / "dropped.mcap"
    write_camera_log(log, frames[:12], drop={5, 6}, compressed=False)
    out = tmp_path / "dropped+etl.mcap"
    code, err = encode("mcap", str(log), "-o", str(out))
    assert code == 0, err
    assert "largest 120.0 ms" in err, err
    spec = os.path.join(ROOT, "examples/bikes/visit.etl")
    code, csv, err = run_etlc("run", spec, "--trace", str(out))
    assert code == 0, err
    assert "frame 5 rejected: missing from the log" in err and "2 of 12 frames rejected" in err, err
    rows = csv.splitlines()[1:]
    assert len(rows) == 12 and rows[5] == "5,,,,," and rows[6] == "6,,,,,"


def test_a_log_the_encoder_cannot_read_is_a_clear_error(tmp_path, frames):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 64)
    code, err = encode("mcap", str(bad), "-o", str(tmp_path / "x.mcap"))
    assert code == 1 and err.startswith("error: ") and "Traceback" not in err, err
    log = tmp_path / "camera.mcap"
    write_camera_log(log, frames[:2], compressed=False)
    code, err = encode("mcap", str(log), "--topic", "/lidar", "-o", str(tmp_path / "x.mcap"))
    assert code == 1 and "no image topic '/lidar'" in err and "/camera/image_raw" in err, err
    code, err = encode("mcap", str(log), "-o", str(log))
    assert code == 1 and "overwrite" in err, err


def test_the_array_message_is_ros2s_own_encoding():
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory

    schema = Schema(id=1, name=rosbag.FLOAT32_MULTI_ARRAY, encoding="ros2msg", data=rosbag.FLOAT32_MULTI_ARRAY_MSGDEF.encode())
    decode = DecoderFactory().decoder_for("cdr", schema)
    values = np.arange(12, dtype=np.float32).reshape(3, 4) / 7
    msg = decode(rosbag.float32_multi_array(values, ["patches", "dims"]))
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [("patches", 3, 12), ("dims", 4, 4)]
    assert msg.layout.data_offset == 0
    assert np.array_equal(np.asarray(msg.data, dtype=np.float32), values.ravel())
