//! The table's integrity check: CRC-32 (IEEE 802.3, the polynomial of zlib
//! and PNG) over every byte of the table, the checksum word itself read as 0.
//! A CRC-32 detects every single-bit flip, every two-bit flip in a table of
//! this size, and every burst of up to 32 flipped bits: a flipped threshold,
//! target value or spec root can no longer load as a different table.

use super::HEADER_WORDS;

/// Header word holding the checksum (docs/FORMAT.md).
pub const CHECKSUM_WORD: usize = 4;

/// The CRC-32 lookup table for the reflected polynomial 0xEDB88320, built at
/// compile time.
const TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
            k += 1;
        }
        table[i] = c;
        i += 1;
    }
    table
};

/// CRC-32 of `bytes` (the standard check value: `"123456789"` → `0xCBF43926`).
///
/// ```
/// assert_eq!(etl_runtime::table::crc32(b"123456789"), 0xCBF4_3926);
/// ```
pub fn crc32(bytes: &[u8]) -> u32 {
    !bytes.iter().fold(!0u32, |c, &b| TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8))
}

/// The checksum of a table's words (little-endian bytes), the checksum word
/// counted as 0.
pub fn table_checksum(words: &[u32]) -> u32 {
    let mut c = !0u32;
    for (i, w) in words.iter().enumerate() {
        let w = if i == CHECKSUM_WORD { 0 } else { *w };
        for b in w.to_le_bytes() {
            c = TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
        }
    }
    !c
}

/// Writes the checksum of `words` (a whole table, nothing after it) into its
/// header. For tools that edit a table on purpose — fuzzers, tests of the
/// validator behind the checksum; `TableBuilder` seals what it builds.
/// Does nothing to a slice shorter than a header.
pub fn seal(words: &mut [u32]) {
    if words.len() >= HEADER_WORDS {
        words[CHECKSUM_WORD] = table_checksum(words);
    }
}
