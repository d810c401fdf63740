//! Where a threshold came from: the calibration records of a table.
//!
//! A predicate whose threshold is `calibrated("file.json")` in the spec
//! carries a record naming its comparison node, the SHA-256 of the
//! calibration file, and the guarantee asked for (mode, α, family), so that a
//! table on a robot says which calibration its thresholds rest on and
//! `etlc dump` can print it. The records change nothing the monitor computes.

use super::NodeId;

/// Words per calibration record: node, mode, α (f32 bits), family, then the
/// file's SHA-256 as 8 words of its bytes in order.
pub const CALIBRATION_WORDS: usize = 12;

/// Which error a calibrated threshold bounds (as `etl_calibrate::Mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CalibrationMode {
    /// A new positive satisfies the predicate with probability ≥ 1 − α.
    Recall,
    /// A new negative satisfies it with probability ≤ α.
    FalseAccept,
}

impl CalibrationMode {
    /// Its word in a record.
    pub const fn to_word(self) -> u32 {
        match self {
            CalibrationMode::Recall => 0,
            CalibrationMode::FalseAccept => 1,
        }
    }
    /// The mode of word `w`, if it is one.
    pub const fn from_word(w: u32) -> Option<CalibrationMode> {
        match w {
            0 => Some(CalibrationMode::Recall),
            1 => Some(CalibrationMode::FalseAccept),
            _ => None,
        }
    }
    /// Its name, as `etlc calibrate --mode` spells it.
    pub const fn name(self) -> &'static str {
        match self {
            CalibrationMode::Recall => "recall",
            CalibrationMode::FalseAccept => "false-accept",
        }
    }
}

/// One calibrated threshold of a table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// The comparison node whose threshold is the calibrated ε.
    pub node: NodeId,
    /// Which error α bounds.
    pub mode: CalibrationMode,
    /// The miscoverage asked for (for the whole family).
    pub alpha: f32,
    /// How many predicates share α (1: this one alone).
    pub family: u32,
    /// SHA-256 of the calibration file's bytes.
    pub file_sha256: [u8; 32],
}

impl Calibration {
    /// The record's words.
    pub fn encode(&self) -> [u32; CALIBRATION_WORDS] {
        let mut w = [0; CALIBRATION_WORDS];
        w[0] = self.node.0;
        w[1] = self.mode.to_word();
        w[2] = self.alpha.to_bits();
        w[3] = self.family;
        for (word, bytes) in w[4..].iter_mut().zip(self.file_sha256.chunks_exact(4)) {
            *word = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
        }
        w
    }

    /// The record of `w`, if its fields are well formed (node range and kind
    /// are the loader's to check): a known mode, 0 < α < 1, family ≥ 1.
    pub fn decode(w: &[u32; CALIBRATION_WORDS]) -> Option<Calibration> {
        let mode = CalibrationMode::from_word(w[1])?;
        let alpha = f32::from_bits(w[2]);
        if !(alpha > 0.0 && alpha < 1.0) || w[3] == 0 {
            return None;
        }
        let mut file_sha256 = [0; 32];
        for (bytes, word) in file_sha256.chunks_exact_mut(4).zip(&w[4..]) {
            bytes.copy_from_slice(&word.to_le_bytes());
        }
        Some(Calibration { node: NodeId(w[0]), mode, alpha, family: w[3], file_sha256 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_round_trip() {
        let c = Calibration {
            node: NodeId(7),
            mode: CalibrationMode::FalseAccept,
            alpha: 0.05,
            family: 3,
            file_sha256: core::array::from_fn(|i| i as u8 * 7),
        };
        assert_eq!(Calibration::decode(&c.encode()), Some(c));
        for bad in [
            Calibration { alpha: 0.0, ..c },
            Calibration { alpha: 1.0, ..c },
            Calibration { alpha: f32::NAN, ..c },
            Calibration { family: 0, ..c },
        ] {
            assert_eq!(Calibration::decode(&bad.encode()), None, "{bad:?}");
        }
        let mut w = c.encode();
        w[1] = 2;
        assert_eq!(Calibration::decode(&w), None);
    }
}
