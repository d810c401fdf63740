#!/usr/bin/env python3
"""A subscriber to an ETL monitor's verdicts over iceoryx2.

`etlc monitor` publishes every verdict on the `<prefix>/verdicts` service as a
`VerdictRecord` (docs/TRANSPORT.md, 48 bytes). With `etlc monitor --explain`
each final verdict also names its witness: the comparison node and the frame
its value comes from. This script prints them as CSV
(`kind,spec,t,frame,lo,hi,witness_frame,witness_node`) until no verdict has
come for `--exit-after-idle` seconds.

    python examples/python/subscribe_verdicts.py --service etl --exit-after-idle 5

Requirements: examples/python/requirements.txt.
"""

import argparse
import ctypes
import sys
import time

import iceoryx2 as iox2
import numpy as np


class VerdictRecord(ctypes.Structure):
    """Matches `etl_runtime::transport::VerdictRecord` (repr(C), 48 bytes)."""

    _fields_ = [
        ("spec", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("t", ctypes.c_uint64),
        ("frame", ctypes.c_uint64),
        ("lo", ctypes.c_float),
        ("hi", ctypes.c_float),
        ("witness_frame", ctypes.c_uint64),
        ("witness_node", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]

    # `VerdictRecord::flags` bits (etl_runtime::transport::flags).
    FINAL, EARLY, VIOLATED, SATISFIED, TRUNCATED, WITNESS = 1, 2, 4, 8, 16, 32

    @staticmethod
    def type_name() -> str:
        """The name the Rust side registers the record under."""
        return "EtlVerdict"

    def kind(self) -> str:
        if self.flags & self.EARLY:
            return "early"
        return "truncated" if self.flags & self.TRUNCATED else "final"

    def witness(self):
        """`(frame, comparison node)` of a final verdict's witness, or None."""
        if self.flags & self.WITNESS:
            return self.witness_frame, self.witness_node
        return None


assert ctypes.sizeof(VerdictRecord) == 48, "the record's layout is docs/TRANSPORT.md's"


# The verdicts service's queue per subscriber (etlc/src/ipc.rs, VERDICT_BUFFER).
VERDICT_BUFFER = 4096


def subscribe(prefix: str):
    """A subscriber to `<prefix>/verdicts` (opened or created with the monitor's settings)."""
    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)
    name = iox2.ServiceName.new(f"{prefix}/verdicts")
    service = (
        node.service_builder(name)
        .publish_subscribe(VerdictRecord)
        .enable_safe_overflow(True)
        .subscriber_max_buffer_size(VERDICT_BUFFER)
        .open_or_create()
    )
    return node, service.subscriber_builder().buffer_size(VERDICT_BUFFER).create()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--service", default="etl", help="service-name prefix")
    parser.add_argument("--exit-after-idle", type=float, default=5.0, help="seconds without a verdict before exiting")
    args = parser.parse_args()
    node, subscriber = subscribe(args.service)
    print("kind,spec,t,frame,lo,hi,witness_frame,witness_node")
    print("subscribed", file=sys.stderr, flush=True)
    last = time.monotonic()
    count = 0
    while time.monotonic() - last < args.exit_after_idle:
        sample = subscriber.receive()
        if sample is None:
            time.sleep(0.01)
            continue
        r = sample.payload().contents
        w = r.witness()
        tail = f"{w[0]},{w[1]}" if w else ","
        # f32 printed as the monitor prints it (shortest round-trip digits).
        lo, hi = str(np.float32(r.lo)), str(np.float32(r.hi))
        print(f"{r.kind()},{r.spec},{r.t},{r.frame},{lo},{hi},{tail}")
        count += 1
        last = time.monotonic()
    print(f"received {count} verdicts", file=sys.stderr)
    del node
    return 0


if __name__ == "__main__":
    sys.exit(main())
