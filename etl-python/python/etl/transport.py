"""The shared-memory payloads of ``etlc monitor`` and ``etlc replay``, as ctypes
structures for iceoryx2's Python binding (docs/TRANSPORT.md).

A perception process publishes each frame on ``<prefix>/frames`` as a ``[f32]``
payload with a :class:`FrameHeader`; the monitor publishes each verdict on
``<prefix>/verdicts`` as a :class:`VerdictRecord`. The layouts are checked
against the Rust types (``etl_runtime::transport``) when this module is
imported, field by field, so a mismatch is an ``ImportError`` here, never a
misread record::

    import iceoryx2 as iox2, etl
    from etl.transport import FrameHeader, VerdictRecord, frames_service
    table = etl.compile("examples/bikes/visit.etl")
    header.layout = table.layout_fingerprint      # the monitor refuses other specs' frames
    ...
    record.describe(table)   # {'kind': 'early', 'spec': 'no_pedestrian', 't': 30, ...}

This module does not import iceoryx2: the binding is the caller's dependency
(``pip install iceoryx2==0.10.0``).
"""

import ctypes

from . import _etl

_LAYOUT = _etl._transport_layout()

#: The default service-name prefix (``etl/frames``, ``etl/verdicts``).
DEFAULT_PREFIX = _LAYOUT["default_prefix"]


def frames_service(prefix=DEFAULT_PREFIX):
    """The frames service's name (publish-subscribe and event) under ``prefix``."""
    return f"{prefix}/frames"


def verdicts_service(prefix=DEFAULT_PREFIX):
    """The verdicts service's name under ``prefix``."""
    return f"{prefix}/verdicts"


class FrameHeader(ctypes.Structure):
    """The user header of every frame sample (``etl_runtime::transport::FrameHeader``).

    ``sequence`` counts from 0 per publisher (a jump is a dropped frame);
    ``publisher`` is fixed for a publisher's life (a new value: it restarted);
    ``layout`` is ``Table.layout_fingerprint`` of the spec the frames are
    encoded for, or 0 to skip the check."""

    _fields_ = [
        ("sequence", ctypes.c_uint64),
        ("timestamp_ns", ctypes.c_uint64),
        ("publisher", ctypes.c_uint64),
        ("frame_len", ctypes.c_uint32),
        ("layout", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        """The name the Rust side registers the header under."""
        return _LAYOUT["FrameHeader"][0]


class VerdictRecord(ctypes.Structure):
    """One verdict as the monitor publishes it (``etl_runtime::transport::VerdictRecord``)."""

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

    @staticmethod
    def type_name():
        """The name the Rust side registers the record under."""
        return _LAYOUT["VerdictRecord"][0]

    def kind(self):
        """``early`` (the sign is certain), ``final``, or ``truncated`` (final,
        but its window was clipped by a break in the stream)."""
        if self.flags & FLAGS["EARLY"]:
            return "early"
        return "truncated" if self.flags & FLAGS["TRUNCATED"] else "final"

    def witness(self):
        """``(frame, comparison node)`` of a final verdict's witness, or ``None``."""
        if self.flags & FLAGS["WITNESS"]:
            return self.witness_frame, self.witness_node
        return None

    def describe(self, table=None):
        """The record as a dict; with the monitor's ``table``, the spec's name
        and the witness's comparison as the spec writes it."""
        witness = self.witness()
        out = {
            "kind": self.kind(),
            "spec": self.spec,
            "t": self.t,
            "frame": self.frame,
            "lo": self.lo,
            "hi": self.hi,
            "witness_frame": witness[0] if witness else None,
            "witness": witness[1] if witness else None,
        }
        if table is not None:
            specs = table.specs
            out["spec"] = specs[self.spec] if self.spec < len(specs) else f"#{self.spec}"
            if witness:
                out["witness"] = table.comparison(witness[1])
        return out


#: ``VerdictRecord.flags`` bits, by name (``FINAL``, ``EARLY``, ``VIOLATED``,
#: ``SATISFIED``, ``TRUNCATED``, ``WITNESS``).
FLAGS = dict(_LAYOUT["flags"])


def _check(cls, name):
    type_name, size, align, fields = _LAYOUT[name]
    mine = [(f, getattr(cls, f).offset) for f, _ in cls._fields_]
    if (ctypes.sizeof(cls), ctypes.alignment(cls), mine) != (size, align, list(fields)):
        raise ImportError(
            f"etl.transport.{name} does not match the Rust type: ctypes has size {ctypes.sizeof(cls)}, "
            f"align {ctypes.alignment(cls)}, fields {mine}; Rust has {size}, {align}, {list(fields)}"
        )


_check(FrameHeader, "FrameHeader")
_check(VerdictRecord, "VerdictRecord")
