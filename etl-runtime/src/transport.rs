//! Shared-memory payloads: what the perception process publishes per camera
//! frame, what the monitor publishes per verdict, and how the monitor tells a
//! dropped frame from a restarted publisher.
//!
//! The types are plain `repr(C)` data in every build (the Python package
//! mirrors their layouts from them, a C publisher from `docs/TRANSPORT.md`);
//! with the `iceoryx2` feature they are also iceoryx2 payloads, and the service
//! names are there.
// The derive implements iceoryx2's unsafe marker trait `ZeroCopySend`; sound
// here because both types are `repr(C)`, `Copy`, and hold no pointers.
#![cfg_attr(feature = "iceoryx2", allow(unsafe_code))]

use crate::Verdict;
use crate::table::MonitorTable;
#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;
#[cfg(feature = "iceoryx2")]
use std::format;
#[cfg(feature = "iceoryx2")]
use std::string::String;

/// Default service-name prefix: services are `etl/frames` and `etl/verdicts`.
pub const DEFAULT_PREFIX: &str = "etl";

/// The frames service under `prefix` (publish-subscribe of `[f32]` with a
/// [`FrameHeader`], and an event service of the same name to wake the monitor).
#[cfg(feature = "iceoryx2")]
pub fn frames_service(prefix: &str) -> String {
    format!("{prefix}/frames")
}

/// The verdicts service under `prefix` (publish-subscribe of [`VerdictRecord`]).
#[cfg(feature = "iceoryx2")]
pub fn verdicts_service(prefix: &str) -> String {
    format!("{prefix}/verdicts")
}

/// The user header of every frame sample. The payload is the frame: every
/// input's floats in declaration order, `frame_len` of them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("EtlFrameHeader"))]
#[repr(C)]
pub struct FrameHeader {
    /// Consecutive from 0 for each publisher; a jump is a dropped frame.
    pub sequence: u64,
    /// When the camera frame was taken (the publisher's clock).
    pub timestamp_ns: u64,
    /// A random number fixed for the life of a publisher: a new value means
    /// the perception process restarted.
    pub publisher: u64,
    /// Floats in the payload.
    pub frame_len: u32,
    /// [`layout_fingerprint`] of the spec the publisher encodes for, or 0 to skip the check.
    pub layout: u32,
}

/// One verdict, as published on the verdicts service.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("EtlVerdict"))]
#[repr(C)]
pub struct VerdictRecord {
    /// Index of the spec in the table.
    pub spec: u32,
    /// [`flags`] bits.
    pub flags: u32,
    /// The time the value is about, as a frame sequence number.
    pub t: u64,
    /// The sequence number of the newest frame when it was emitted.
    pub frame: u64,
    /// `lo ≤ ρ(spec, t)`.
    pub lo: f32,
    /// `ρ(spec, t) ≤ hi`.
    pub hi: f32,
    /// With [`flags::WITNESS`]: the stream frame of the comparison the value
    /// comes from ([`crate::Verdict::witness`]); [`VerdictRecord::NONE`] otherwise.
    pub witness_frame: u64,
    /// With [`flags::WITNESS`]: that comparison's node (`etlc dump` lists it);
    /// `u32::MAX` otherwise.
    pub witness_node: u32,
    /// Zero.
    pub reserved: u32,
}

// docs/TRANSPORT.md's layouts, which the Python package's ctypes mirror
// (etl-python/python/etl/transport.py) checks field by field at import.
const _: () = assert!(core::mem::size_of::<VerdictRecord>() == 48 && core::mem::align_of::<VerdictRecord>() == 8);
const _: () = assert!(core::mem::size_of::<FrameHeader>() == 32 && core::mem::align_of::<FrameHeader>() == 8);

/// The names each payload is registered under in iceoryx2 (its `type_name`).
pub const FRAME_HEADER_TYPE_NAME: &str = "EtlFrameHeader";
/// See [`FRAME_HEADER_TYPE_NAME`].
pub const VERDICT_TYPE_NAME: &str = "EtlVerdict";

/// Bits of [`VerdictRecord::flags`].
pub mod flags {
    /// The value is final (`lo == hi == ρ`).
    pub const FINAL: u32 = 1;
    /// An early verdict: the sign is certain before the value is final.
    pub const EARLY: u32 = 2;
    /// `hi < 0`.
    pub const VIOLATED: u32 = 4;
    /// `lo > 0`.
    pub const SATISFIED: u32 = 8;
    /// The stream broke (dropped frames, a new publisher, or the monitor
    /// stopping) before this time's window was complete: the value was computed
    /// with the window clipped at the break, as at the end of a trace, and is
    /// not the value over the whole window.
    pub const TRUNCATED: u32 = 16;
    /// The record names the comparison and frame its value comes from
    /// (`witness_frame`, `witness_node`): a monitor with witnesses, a final
    /// value that comes from a comparison (not a constant or an empty window).
    pub const WITNESS: u32 = 32;
}

impl VerdictRecord {
    /// `witness_frame` of a record without a witness.
    pub const NONE: u64 = u64::MAX;

    /// The record of `v`, with times shifted by `base` (the sequence number of
    /// the monitor's frame 0) and extra flag bits; `table` finds the witness's
    /// comparison node.
    pub fn new(v: &Verdict, table: &MonitorTable<'_>, base: u64, extra: u32) -> VerdictRecord {
        let mut f = extra;
        f |= if v.is_final { flags::FINAL } else { flags::EARLY };
        if v.is_violation() {
            f |= flags::VIOLATED;
        }
        if v.is_satisfaction() {
            f |= flags::SATISFIED;
        }
        let witness = v.witness.and_then(|w| table.witness_comparison(w));
        if witness.is_some() {
            f |= flags::WITNESS;
        }
        VerdictRecord {
            spec: v.spec.0,
            flags: f,
            t: base + v.t,
            frame: base + v.frame,
            lo: v.lo,
            hi: v.hi,
            witness_frame: witness.map_or(Self::NONE, |(frame, _)| base + frame),
            witness_node: witness.map_or(u32::MAX, |(_, node)| node.0),
            reserved: 0,
        }
    }
}

/// The layout fingerprint of a table (see [`MonitorTable::layout_fingerprint`]).
pub fn layout_fingerprint(table: &MonitorTable<'_>) -> u32 {
    table.layout_fingerprint()
}

/// What a frame's header says about the stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Continuity {
    /// The first frame seen.
    First,
    /// The next frame.
    Next,
    /// `missing` frames were dropped before this one.
    Gap {
        /// How many.
        missing: u64,
    },
    /// A different publisher (the perception process restarted).
    NewPublisher,
    /// A sequence number already seen (or older): a stale or duplicated frame.
    Stale,
}

/// Tracks sequence numbers; counts what it finds.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sequence {
    last: Option<(u64, u64)>,
    /// Gaps seen.
    pub gaps: u64,
    /// Frames missing in all gaps.
    pub missing: u64,
    /// Publisher changes seen.
    pub publishers: u64,
    /// Stale frames seen.
    pub stale: u64,
}

impl Sequence {
    /// Classifies `header` against the previous frame and remembers it
    /// (unless it is stale).
    ///
    /// ```
    /// use etl_runtime::transport::{Continuity, FrameHeader, Sequence};
    /// let mut s = Sequence::default();
    /// let h = |sequence| FrameHeader { sequence, publisher: 7, ..Default::default() };
    /// assert_eq!(s.observe(&h(0)), Continuity::First);
    /// assert_eq!(s.observe(&h(1)), Continuity::Next);
    /// assert_eq!(s.observe(&h(5)), Continuity::Gap { missing: 3 });
    /// assert_eq!(s.observe(&h(5)), Continuity::Stale);
    /// assert_eq!((s.gaps, s.missing), (1, 3));
    /// ```
    pub fn observe(&mut self, header: &FrameHeader) -> Continuity {
        let c = match self.last {
            None => Continuity::First,
            Some((publisher, _)) if publisher != header.publisher => {
                self.publishers += 1;
                Continuity::NewPublisher
            }
            Some((_, seq)) if header.sequence == seq + 1 => Continuity::Next,
            Some((_, seq)) if header.sequence > seq + 1 => {
                let missing = header.sequence - seq - 1;
                self.gaps += 1;
                self.missing += missing;
                Continuity::Gap { missing }
            }
            Some(_) => {
                self.stale += 1;
                return Continuity::Stale;
            }
        };
        self.last = Some((header.publisher, header.sequence));
        c
    }
}
