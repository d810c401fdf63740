//! The four MCAP records a trace needs (schema, channel, message, chunk),
//! parsed here with every length checked against the bytes that are there.
//!
//! Foxglove's `mcap` crate frames the records; its own parser allocates what
//! a record's string lengths declare before reading them (a 50-byte record
//! asked for 4 GiB under the fuzzer: `cargo +nightly fuzz run mcap`), so the
//! records whose fields matter are read by this module, and no other is
//! parsed at all. Layouts: <https://mcap.dev/spec> (little-endian).

/// The opcodes read.
pub(super) const SCHEMA: u8 = 0x03;
pub(super) const CHANNEL: u8 = 0x04;
pub(super) const MESSAGE: u8 = 0x05;
pub(super) const CHUNK: u8 = 0x06;

/// A schema record's id and name (its encoding and data are not needed: the
/// name says which message it is).
#[derive(Debug)]
pub(super) struct Schema<'a> {
    pub id: u16,
    pub name: &'a str,
}

/// A channel record's id, schema, topic and message encoding.
#[derive(Debug)]
pub(super) struct Channel<'a> {
    pub id: u16,
    pub schema_id: u16,
    pub topic: &'a str,
    pub message_encoding: &'a str,
}

/// A message record.
#[derive(Debug)]
pub(super) struct Message<'a> {
    pub channel_id: u16,
    pub sequence: u32,
    pub log_time: u64,
    pub data: &'a [u8],
}

/// A chunk record: its compression, sizes, checksum and (compressed) records.
#[derive(Debug)]
pub(super) struct Chunk<'a> {
    pub uncompressed_size: u64,
    pub uncompressed_crc: u32,
    pub compression: &'a str,
    pub records: &'a [u8],
}

/// A cursor over a record's body.
struct Fields<'a> {
    rest: &'a [u8],
    record: &'static str,
}

impl<'a> Fields<'a> {
    fn new(body: &'a [u8], record: &'static str) -> Fields<'a> {
        Fields { rest: body, record }
    }

    fn bytes(&mut self, n: u64) -> Result<&'a [u8], String> {
        let n = usize::try_from(n).ok().filter(|&n| n <= self.rest.len());
        let n = n.ok_or_else(|| format!("a {} record cut short (a field runs past its end)", self.record))?;
        let (field, rest) = self.rest.split_at(n);
        self.rest = rest;
        Ok(field)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let field = self.bytes(N as u64)?;
        let mut out = [0; N];
        out.copy_from_slice(field);
        Ok(out)
    }

    fn u16(&mut self) -> Result<u16, String> {
        self.array().map(u16::from_le_bytes)
    }

    fn u32(&mut self) -> Result<u32, String> {
        self.array().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Result<u64, String> {
        self.array().map(u64::from_le_bytes)
    }

    /// A string: a `u32` byte length, then UTF-8.
    fn string(&mut self) -> Result<&'a str, String> {
        let len = self.u32()?;
        let bytes = self.bytes(u64::from(len))?;
        std::str::from_utf8(bytes).map_err(|_| format!("a {} record with a string that is not UTF-8", self.record))
    }
}

pub(super) fn schema(body: &[u8]) -> Result<Schema<'_>, String> {
    let mut f = Fields::new(body, "schema");
    Ok(Schema { id: f.u16()?, name: f.string()? })
}

pub(super) fn channel(body: &[u8]) -> Result<Channel<'_>, String> {
    let mut f = Fields::new(body, "channel");
    let (id, schema_id) = (f.u16()?, f.u16()?);
    let (topic, message_encoding) = (f.string()?, f.string()?);
    Ok(Channel { id, schema_id, topic, message_encoding })
}

pub(super) fn message(body: &[u8]) -> Result<Message<'_>, String> {
    let mut f = Fields::new(body, "message");
    let (channel_id, sequence, log_time) = (f.u16()?, f.u32()?, f.u64()?);
    let _publish_time = f.u64()?;
    Ok(Message { channel_id, sequence, log_time, data: f.rest })
}

pub(super) fn chunk(body: &[u8]) -> Result<Chunk<'_>, String> {
    let mut f = Fields::new(body, "chunk");
    let (_start, _end) = (f.u64()?, f.u64()?);
    let (uncompressed_size, uncompressed_crc) = (f.u64()?, f.u32()?);
    let compression = f.string()?;
    let len = f.u64()?;
    let records = f.bytes(len)?;
    Ok(Chunk { uncompressed_size, uncompressed_crc, compression, records })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_cut_and_every_huge_length_is_an_error() {
        let mut body = vec![1, 0, 2, 0];
        for s in ["/etl/z", "cdr"] {
            body.extend((s.len() as u32).to_le_bytes());
            body.extend(s.as_bytes());
        }
        body.extend(0u32.to_le_bytes()); // metadata: an empty map
        let c = channel(&body).unwrap();
        assert_eq!((c.id, c.schema_id, c.topic, c.message_encoding), (1, 2, "/etl/z", "cdr"));
        for cut in 0..body.len() - 4 {
            assert!(channel(&body[..cut]).is_err(), "cut at {cut}");
        }
        let mut huge = body.clone();
        huge[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(channel(&huge).unwrap_err().contains("cut short"));
        let mut chunk_body = vec![0; 28];
        chunk_body.extend(0u32.to_le_bytes());
        chunk_body.extend(u64::MAX.to_le_bytes());
        assert!(chunk(&chunk_body).unwrap_err().contains("cut short"));
    }
}
