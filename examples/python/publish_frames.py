#!/usr/bin/env python3
"""A perception-side publisher: sends embeddings to an ETL monitor over iceoryx2.

Each frame is one sample on the `<prefix>/frames` service: a `[f32]` payload
(every input's floats, in the spec's declaration order) and the `FrameHeader`
of the `etl` package (`etl.transport`, docs/TRANSPORT.md). After each send it
notifies the `<prefix>/frames` event service, which wakes the monitor. With
`--spec`, each header carries the spec's layout fingerprint
(`etl.compile(spec).layout_fingerprint`), so the monitor refuses frames encoded
for another spec.

    python examples/python/publish_frames.py examples/reach_avoid/trace.npy --spec examples/reach_avoid/spec.etl --rate 30

A real perception process would call `Frames.publish(embedding)` once per
camera frame; this script replays a recorded `.npy` trace (n × floats).
Requirements: examples/python/requirements.txt and the etl package
(`pip install ./etl-python`).
"""

import argparse
import ctypes
import os
import sys
import time

import iceoryx2 as iox2
import numpy as np
from etl.transport import FrameHeader, frames_service


class Frames:
    """Publishes frames of `frame_len` floats on `<prefix>/frames`."""

    def __init__(self, frame_len: int, prefix: str = "etl", buffer: int = 64, layout: int = 0):
        iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
        self.node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)
        name = iox2.ServiceName.new(frames_service(prefix))
        # Must match the monitor's settings (etlc/src/ipc.rs).
        service = (
            self.node.service_builder(name)
            .publish_subscribe(iox2.Slice[ctypes.c_float])
            .user_header(FrameHeader)
            .enable_safe_overflow(True)
            .subscriber_max_buffer_size(buffer)
            .history_size(0)
            .max_publishers(4)
            .open_or_create()
        )
        self.publisher = service.publisher_builder().initial_max_slice_len(frame_len).create()
        self.notifier = self.node.service_builder(name).event().open_or_create().notifier_builder().create()
        self.frame_len = frame_len
        self.layout = layout
        self.sequence = 0
        # Distinct per run, so the monitor notices a restarted publisher.
        self.publisher_id = (os.getpid() << 40) ^ time.time_ns()
        self.publisher_id &= (1 << 64) - 1

    def publish(self, frame: np.ndarray) -> None:
        """Sends one frame (any float array with `frame_len` elements)."""
        values = np.ascontiguousarray(frame, dtype=np.float32).reshape(-1)
        if values.size != self.frame_len:
            raise ValueError(f"frame has {values.size} floats, expected {self.frame_len}")
        # Loan exactly frame_len elements; do not rely on Slice.len(), which counts
        # bytes rather than f32 elements in this binding.
        sample = self.publisher.loan_slice_uninit(self.frame_len)
        header = sample.user_header().contents
        header.sequence = self.sequence
        header.timestamp_ns = time.time_ns()
        header.publisher = self.publisher_id
        header.frame_len = self.frame_len
        header.layout = self.layout
        ctypes.memmove(sample.payload_ptr, values.ctypes.data, values.nbytes)
        sample.assume_init().send()
        self.notifier.notify()
        self.sequence += 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("trace", help=".npy file: n frames × floats (or n × patches × dims)")
    parser.add_argument("--rate", type=float, default=30.0, help="frames per second (0: as fast as possible)")
    parser.add_argument("--service", default="etl", help="service-name prefix")
    parser.add_argument("--buffer", type=int, default=64, help="frames service queue size (as the monitor's)")
    parser.add_argument("--spec", help="the spec (or table) the frames are for: its layout fingerprint goes in each header")
    parser.add_argument("--layout", type=lambda s: int(s, 0), default=0, help="or the fingerprint itself (etlc dump prints it)")
    parser.add_argument("--linger", type=float, default=0.5, help="seconds to stay alive after the last frame")
    args = parser.parse_args()

    trace = np.load(args.trace).astype(np.float32)
    frames = trace.reshape(trace.shape[0], -1)
    layout = args.layout
    if args.spec:
        import etl

        table = etl.Table.load(args.spec) if args.spec.endswith(".etlm") else etl.compile(args.spec)
        if table.frame_len != frames.shape[1]:
            print(f"error: the trace's frames have {frames.shape[1]} floats, the spec's {table.frame_len}", file=sys.stderr)
            return 1
        layout = table.layout_fingerprint
    out = Frames(frames.shape[1], args.service, args.buffer, layout)
    start = time.monotonic()
    for k, frame in enumerate(frames):
        if args.rate > 0:
            delay = start + k / args.rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        out.publish(frame)
    time.sleep(args.linger)
    print(f"published {len(frames)} frames", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
