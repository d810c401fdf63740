#!/usr/bin/env python3
"""A subscriber to an ETL monitor's verdicts over iceoryx2.

`etlc monitor` publishes every verdict on the `<prefix>/verdicts` service as a
`VerdictRecord` (the etl package's `etl.transport`, docs/TRANSPORT.md). With
`etlc monitor --explain` each final verdict also names its witness: the
comparison node and the frame its value comes from. This script prints them
as CSV (`kind,spec,t,frame,lo,hi,witness_frame,witness_node`) until no verdict
has come for `--exit-after-idle` seconds. With `--spec` (the monitor's spec),
specs are named and a last column quotes the witness's comparison.

    python examples/python/subscribe_verdicts.py --service etl --spec examples/reach_avoid/spec.etl

Requirements: examples/python/requirements.txt and the etl package
(`pip install ./etl-python`).
"""

import argparse
import sys
import time

import iceoryx2 as iox2
import numpy as np
from etl.transport import VerdictRecord, verdicts_service

# The verdicts service's queue per subscriber (etlc/src/ipc.rs, VERDICT_BUFFER).
VERDICT_BUFFER = 4096


def subscribe(prefix: str):
    """A subscriber to `<prefix>/verdicts` (opened or created with the monitor's settings)."""
    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)
    name = iox2.ServiceName.new(verdicts_service(prefix))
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
    parser.add_argument("--spec", help="the monitor's spec (or table): name the specs and the witnesses' comparisons")
    args = parser.parse_args()
    table = None
    if args.spec:
        import etl

        table = etl.Table.load(args.spec) if args.spec.endswith(".etlm") else etl.compile(args.spec)
    node, subscriber = subscribe(args.service)
    print("kind,spec,t,frame,lo,hi,witness_frame,witness_node" + (",witness" if table else ""))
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
        spec = r.spec
        if table is not None:
            d = r.describe(table)
            spec = d["spec"]
            tail += f',"{d["witness"]}"' if w else ","
        # f32 printed as the monitor prints it (shortest round-trip digits).
        lo, hi = str(np.float32(r.lo)), str(np.float32(r.hi))
        print(f"{r.kind()},{spec},{r.t},{r.frame},{lo},{hi},{tail}")
        count += 1
        last = time.monotonic()
    print(f"received {count} verdicts", file=sys.stderr)
    del node
    return 0


if __name__ == "__main__":
    sys.exit(main())
