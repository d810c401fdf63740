//! MCAP traces (ROS 2's bag format), read as they go.
//!
//! Each input reads one topic: the topic named like the input (`z`, `/z`, or
//! any topic ending in `/z`, such as `/etl/z`); two matching topics are an
//! error that names both, and other topics (the robot's images, its odometry)
//! are skipped. A topic carries one message per frame (see [`super::ros2`]).
//! With several inputs, frame `t` takes the `t`-th message of every input's
//! topic, and they must share their log time: they come from one frame clock.
//!
//! **Time.** Frames follow their messages' log times, which must not go
//! backwards. Without a `rate` in the spec, every message is a frame and the
//! times are not otherwise read. With `rate R Hz`, a log's frames are meant to
//! be `1/R` s apart: a gap of `g` seconds after a frame counts as
//! `round(g · R)` periods, the frames between are **missing** (reported and
//! treated as a rejected frame is: the monitor restarts after them, as
//! `etlc monitor` does after dropped frames), and a gap under half a period is
//! an error (the log runs faster than the spec says; encode every n-th
//! frame). A gap of more than [`MAX_GAP`] frames, or more frames missing than
//! received, is an error: such a log is not one recording at the spec's rate.

use super::mcap_records as records;
use super::ros2::Message;
use etl_runtime::table::InputKind;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::{HashMap, VecDeque};
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// The most frames one gap in a log may skip.
pub const MAX_GAP: u64 = 1024;
/// The most messages of one input held while waiting for another input's
/// message at the same time (memory stays bounded whatever the file).
const MAX_QUEUED: usize = 4096;
/// The largest record (a message, a chunk's record) read: 256 MiB.
const MAX_RECORD: usize = 256 << 20;
/// The most bytes read from the file at once.
const READ_SIZE: usize = 1 << 20;
/// The most topics an error lists.
const MAX_TOPICS_LISTED: usize = 32;

/// One input's topic and the messages read from it but not yet framed.
struct Stream {
    name: String,
    kind: InputKind,
    /// Where its values start in a frame.
    offset: usize,
    /// The topic it reads, once a channel named so has been seen.
    topic: Option<String>,
    /// Log times and values, oldest first.
    queue: VecDeque<(u64, Vec<f32>)>,
}

/// An MCAP log's frames for the inputs, a frame at a time.
pub struct McapFrames {
    file: Box<dyn Read>,
    reader: LinearReader,
    /// True once the reader has seen the file's end.
    ended: bool,
    /// The records of the chunk being read (decompressed), and where the
    /// next one starts.
    chunk: Vec<u8>,
    chunk_at: usize,
    /// What the records said so far (a field of its own, so that a record can
    /// be handled while it is still borrowed from the reader or the chunk).
    log: Topics,
    rate_hz: Option<f64>,
    /// The log time of the frame read last.
    last_time: Option<u64>,
    /// Frames received, and frames missing before the one read last.
    received: u64,
    missing_total: u64,
    missing: u64,
}

/// The inputs' streams and what the log's schema and channel records bound
/// them to.
struct Topics {
    inputs: Vec<Stream>,
    /// Schema id → its message type, if it is one an input can read.
    schemas: HashMap<u16, Result<Message, String>>,
    /// Channel id → the input it feeds and the message it carries.
    channels: HashMap<u16, (usize, Message)>,
    /// The first topics seen, for the error when an input has none.
    seen: Vec<String>,
}

impl McapFrames {
    /// The log at `path`, for inputs `(name, kind)` (declaration order) and
    /// the spec's `rate`.
    ///
    /// # Errors
    /// The file cannot be opened.
    pub fn open(path: &Path, inputs: &[(String, InputKind)], rate_hz: Option<f64>) -> Result<McapFrames, String> {
        let file = File::open(path).map_err(|e| format!("cannot open: {e}"))?;
        Ok(McapFrames::from_reader(Box::new(file), inputs, rate_hz))
    }

    /// The log read from `reader` (a file, a pipe, bytes in memory).
    pub fn from_reader(reader: Box<dyn Read>, inputs: &[(String, InputKind)], rate_hz: Option<f64>) -> McapFrames {
        // Chunks whole: `unpack` reads their records (see the Cargo.toml).
        let options = LinearReaderOptions::default().with_emit_chunks(true).with_record_length_limit(MAX_RECORD);
        let mut offset = 0;
        let inputs = inputs
            .iter()
            .map(|(name, kind)| {
                offset += kind.len();
                Stream {
                    name: name.clone(),
                    kind: *kind,
                    offset: offset - kind.len(),
                    topic: None,
                    queue: VecDeque::new(),
                }
            })
            .collect();
        McapFrames {
            file: reader,
            reader: LinearReader::new_with_options(options),
            ended: false,
            chunk: vec![],
            chunk_at: 0,
            log: Topics { inputs, schemas: HashMap::new(), channels: HashMap::new(), seen: vec![] },
            rate_hz: rate_hz.filter(|r| r.is_finite() && *r > 0.0),
            last_time: None,
            received: 0,
            missing_total: 0,
            missing: 0,
        }
    }

    /// Frames missing from the log just before the frame read last.
    pub fn missing_before(&self) -> u64 {
        self.missing
    }

    /// The log time of the frame read last, in nanoseconds.
    pub fn time_ns(&self) -> Option<u64> {
        self.last_time
    }

    /// Reads the next frame into `out` (the inputs' floats, in order): `false`
    /// at the end of the log.
    ///
    /// # Errors
    /// Why the log cannot be read as frames (see the module's doc), located
    /// by frame, topic or message.
    pub fn next_frame(&mut self, out: &mut [f32]) -> Result<bool, String> {
        loop {
            if self.log.inputs.iter().all(|s| !s.queue.is_empty()) {
                return self.frame(out).map(|()| true);
            }
            if self.ended {
                return self.end();
            }
            self.read_record()?;
        }
    }

    /// Takes one message of every input into `out`, and places it in time.
    fn frame(&mut self, out: &mut [f32]) -> Result<(), String> {
        let t = self.received;
        let mut time = None;
        for s in &mut self.log.inputs {
            let Some((at, values)) = s.queue.pop_front() else { continue };
            match time {
                Some((first, ref name)) if first != at => {
                    return Err(format!(
                        "frame {t}: input `{}` has a message at {} but input `{name}` at {}: inputs on different topics must share their log times",
                        s.name,
                        seconds(at),
                        seconds(first)
                    ));
                }
                Some(_) => {}
                None => time = Some((at, s.name.clone())),
            }
            out[s.offset..s.offset + s.kind.len()].copy_from_slice(&values);
        }
        let Some((at, _)) = time else { return Ok(()) };
        self.missing = match self.last_time {
            None => 0,
            Some(last) if at < last => {
                return Err(format!(
                    "frame {t}: its log time {} is before the previous frame's {}: the messages are out of order",
                    seconds(at),
                    seconds(last)
                ));
            }
            Some(last) => match self.rate_hz {
                None => 0,
                Some(rate) => self.periods(t, at - last, rate)? - 1,
            },
        };
        self.missing_total += self.missing;
        self.received += 1;
        if self.missing_total > self.received + MAX_GAP {
            return Err(format!(
                "frame {t}: {} frames are missing from the log, more than it holds: not one recording at the spec's rate",
                self.missing_total
            ));
        }
        self.last_time = Some(at);
        Ok(())
    }

    /// How many periods of `rate` a gap of `gap_ns` before frame `t` spans.
    fn periods(&self, t: u64, gap_ns: u64, rate: f64) -> Result<u64, String> {
        let periods = (gap_ns as f64 * 1e-9 * rate).round();
        if periods < 1.0 {
            return Err(format!(
                "frame {t}: it comes {} after the previous frame, under half a period of the spec's rate {rate} Hz: the log runs faster than the spec says (encode every n-th frame)",
                seconds(gap_ns)
            ));
        }
        if periods > (MAX_GAP + 1) as f64 {
            return Err(format!(
                "frame {t}: a gap of {} ({periods} periods at {rate} Hz) before it: more than {MAX_GAP} frames missing at once; split the log",
                seconds(gap_ns)
            ));
        }
        Ok(periods as u64)
    }

    /// At the file's end: every input must have had a topic, and all the same
    /// number of messages.
    fn end(&self) -> Result<bool, String> {
        if let Some(s) = self.log.inputs.iter().find(|s| s.topic.is_none()) {
            let more = if self.log.seen.len() == MAX_TOPICS_LISTED { ", ..." } else { "" };
            let topics = if self.log.seen.is_empty() { "none".to_string() } else { self.log.seen.join(", ") + more };
            return Err(format!(
                "no topic for input `{}` (a topic `{0}`, `/{0}` or ending in `/{0}`); the log's topics: {topics}",
                s.name
            ));
        }
        if let Some(s) = self.log.inputs.iter().find(|s| !s.queue.is_empty()) {
            return Err(format!(
                "input `{}` has {} more message(s) than another input: after frame {} the inputs' topics do not line up",
                s.name,
                s.queue.len(),
                self.received
            ));
        }
        Ok(false)
    }

    /// Reads and handles one record (or more of the file).
    fn read_record(&mut self) -> Result<(), String> {
        if self.chunk_at < self.chunk.len() {
            let (opcode, body) = next_in_chunk(&self.chunk, &mut self.chunk_at)?;
            return self.log.record(opcode, body);
        }
        let event = match self.reader.next_event() {
            None => {
                self.ended = true;
                return Ok(());
            }
            Some(event) => event.map_err(|e| format!("not a readable MCAP file: {e}"))?,
        };
        match event {
            LinearReadEvent::ReadRequest(need) => {
                let buf = self.reader.insert(need.clamp(1, READ_SIZE));
                let n = self.file.read(buf).map_err(|e| format!("cannot read: {e}"))?;
                self.reader.notify_read(n);
                Ok(())
            }
            LinearReadEvent::Record { opcode: records::CHUNK, data } => {
                self.chunk = unpack(&records::chunk(data)?)?;
                self.chunk_at = 0;
                Ok(())
            }
            LinearReadEvent::Record { opcode, data } => self.log.record(opcode, data),
        }
    }
}

impl Topics {
    /// Handles one record outside or inside a chunk.
    fn record(&mut self, opcode: u8, body: &[u8]) -> Result<(), String> {
        match opcode {
            records::SCHEMA => {
                let schema = records::schema(body)?;
                let message = Message::from_schema(schema.name).ok_or_else(|| schema.name.to_string());
                self.schemas.insert(schema.id, message);
            }
            records::CHANNEL => self.channel(&records::channel(body)?)?,
            records::MESSAGE => {
                let m = records::message(body)?;
                let Some(&(input, message)) = self.channels.get(&m.channel_id) else { return Ok(()) };
                let s = &mut self.inputs[input];
                let mut values = vec![0.0; s.kind.len()];
                message.decode(m.data, s.kind, &mut values).map_err(|e| {
                    format!("message {} on topic {}: {e}", m.sequence, s.topic.as_deref().unwrap_or("?"))
                })?;
                s.queue.push_back((m.log_time, values));
                if s.queue.len() > MAX_QUEUED {
                    return Err(format!(
                        "input `{}` has {MAX_QUEUED} messages with none of another input at the same time: the inputs' topics do not line up",
                        s.name
                    ));
                }
            }
            records::CHUNK => return Err("a chunk inside a chunk".into()),
            // Everything else (the header, index and summary records,
            // attachments, metadata) says nothing about the frames: not parsed.
            _ => {}
        }
        Ok(())
    }

    /// A channel: if its topic names an input, that input reads it.
    fn channel(&mut self, channel: &records::Channel<'_>) -> Result<(), String> {
        let topic = channel.topic.to_string();
        // For the error that lists them: the first few distinct topics (a
        // crafted log may hold a channel record per message; a list scanned
        // per record would cost its square).
        if self.seen.len() < MAX_TOPICS_LISTED && !self.seen.contains(&topic) {
            self.seen.push(topic.clone());
        }
        let Some(input) = self.inputs.iter().position(|s| names_input(&topic, &s.name)) else { return Ok(()) };
        let s = &mut self.inputs[input];
        match &s.topic {
            Some(bound) if *bound != topic => {
                return Err(format!("two topics match input `{}`: {bound} and {topic}; keep one", s.name));
            }
            _ => s.topic = Some(topic.clone()),
        }
        let schema = match self.schemas.get(&channel.schema_id) {
            Some(Ok(message)) => Ok(*message),
            Some(Err(name)) => Err(name.clone()),
            None => Err("no schema".to_string()),
        };
        let supported = Message::ALL.map(Message::name).join(", ");
        let message = schema.map_err(|name| {
            format!("topic {topic} (input `{}`) carries {name}; an input reads one of {supported}", s.name)
        })?;
        if channel.message_encoding != "cdr" {
            return Err(format!(
                "topic {topic} (input `{}`) is encoded as `{}`; an input reads ROS 2's `cdr`",
                s.name, channel.message_encoding
            ));
        }
        if !message.fits(s.kind) {
            return Err(format!(
                "topic {topic} carries {}, which holds one number; input `{}` needs {}",
                message.name(),
                s.name,
                super::expected_shape(s.kind)
            ));
        }
        self.channels.insert(channel.id, (input, message));
        Ok(())
    }
}

/// A chunk's records, decompressed and checked against the sizes and the
/// checksum its header gives (at most [`MAX_RECORD`] bytes).
fn unpack(chunk: &records::Chunk<'_>) -> Result<Vec<u8>, String> {
    let (header, data) = (chunk, chunk.records);
    let size = usize::try_from(header.uncompressed_size).ok().filter(|&n| n <= MAX_RECORD);
    let size = size.ok_or_else(|| format!("a chunk of {} bytes (at most {MAX_RECORD})", header.uncompressed_size))?;
    let records = match header.compression {
        "" => data.to_vec(),
        "zstd" => zstd::bulk::decompress(data, size).map_err(|e| format!("a chunk that does not decompress: {e}"))?,
        "lz4" => {
            let mut out = Vec::new();
            let decoder = lz4::Decoder::new(data).map_err(|e| format!("a chunk that does not decompress: {e}"))?;
            decoder
                .take(size as u64 + 1)
                .read_to_end(&mut out)
                .map_err(|e| format!("a chunk that does not decompress: {e}"))?;
            out
        }
        other => return Err(format!("a chunk compressed with `{other}` (this reader knows zstd and lz4)")),
    };
    if records.len() != size {
        return Err(format!("a chunk of {} bytes where its header says {size}", records.len()));
    }
    // A checksum of 0 means none was written.
    if header.uncompressed_crc != 0 && crc32fast::hash(&records) != header.uncompressed_crc {
        return Err("a chunk whose checksum does not match: the file is corrupt".into());
    }
    Ok(records)
}

/// The record of `chunk` at `*at` (its opcode and body), moving `*at` past it.
fn next_in_chunk<'a>(chunk: &'a [u8], at: &mut usize) -> Result<(u8, &'a [u8]), String> {
    let rest = &chunk[(*at).min(chunk.len())..];
    let Some((&[opcode, l0, l1, l2, l3, l4, l5, l6, l7], rest)) = rest.split_first_chunk::<9>() else {
        return Err("a chunk that ends inside a record".into());
    };
    let len = u64::from_le_bytes([l0, l1, l2, l3, l4, l5, l6, l7]);
    let body = usize::try_from(len).ok().and_then(|len| rest.get(..len));
    let body = body.ok_or_else(|| format!("a record of {len} bytes runs past the end of its chunk"))?;
    *at += 9 + body.len();
    Ok((opcode, body))
}

/// Whether `topic` is the topic of input `name`: `name`, `/name`, or any
/// topic whose last part is `name`.
fn names_input(topic: &str, name: &str) -> bool {
    topic == name || topic.rsplit('/').next() == Some(name)
}

/// A log time as seconds, for messages.
fn seconds(ns: u64) -> String {
    format!("{:.3} s", ns as f64 * 1e-9)
}

#[cfg(test)]
mod tests {
    use super::super::ros2::float32_multi_array;
    use super::*;
    use std::collections::BTreeMap;

    /// One channel of a test log: its topic, schema name and messages
    /// `(log time in ns, CDR bytes)`.
    struct Topic<'a> {
        topic: &'a str,
        schema: &'a str,
        messages: Vec<(u64, Vec<u8>)>,
    }

    /// An MCAP file (zstd chunks, as the Python writer makes) with `topics`,
    /// their messages interleaved in time order.
    fn log(topics: &[Topic<'_>]) -> Vec<u8> {
        write_log(topics, true, true)
    }

    /// The same, the messages in time order if `sorted` (else as given), the
    /// chunks zstd-compressed if `compressed`.
    fn write_log(topics: &[Topic<'_>], sorted: bool, compressed: bool) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        let compression = compressed.then_some(mcap::Compression::Zstd);
        let mut w = mcap::WriteOptions::new().compression(compression).create(&mut out).unwrap();
        let mut all = vec![];
        for t in topics {
            let schema = w.add_schema(t.schema, "ros2msg", b"float32[] data").unwrap();
            let channel = w.add_channel(schema, t.topic, "cdr", &BTreeMap::new()).unwrap();
            for (time, data) in &t.messages {
                all.push((*time, channel, data.clone()));
            }
        }
        if sorted {
            all.sort_by_key(|(time, _, _)| *time);
        }
        for (k, (time, channel_id, data)) in all.into_iter().enumerate() {
            let header =
                mcap::records::MessageHeader { channel_id, sequence: k as u32, log_time: time, publish_time: time };
            w.write_to_known_channel(&header, &data).unwrap();
        }
        w.finish().unwrap();
        drop(w);
        out.into_inner()
    }

    fn vectors<'a>(topic: &'a str, times: &[u64], dims: u32, first: f32) -> Topic<'a> {
        let messages = times
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                let values: Vec<f32> = (0..dims).map(|i| first + k as f32 + i as f32 / 10.0).collect();
                (t, float32_multi_array(&[dims], &values))
            })
            .collect();
        Topic { topic, schema: "std_msgs/msg/Float32MultiArray", messages }
    }

    /// Reads every frame of `bytes` for `inputs`: the frames and the missing
    /// count before each, or the error.
    fn read(bytes: &[u8], inputs: &[(&str, InputKind)], rate: Option<f64>) -> Result<Vec<(u64, Vec<f32>)>, String> {
        let dir = std::env::temp_dir().join(format!("etl-mcap-{}-{:x}", std::process::id(), crc(bytes)));
        std::fs::write(&dir, bytes).unwrap();
        let inputs: Vec<(String, InputKind)> = inputs.iter().map(|(n, k)| (n.to_string(), *k)).collect();
        let result = (|| {
            let mut log = McapFrames::open(&dir, &inputs, rate)?;
            let mut frame = vec![0.0; inputs.iter().map(|(_, k)| k.len()).sum()];
            let mut frames = vec![];
            while log.next_frame(&mut frame)? {
                frames.push((log.missing_before(), frame.clone()));
            }
            Ok(frames)
        })();
        let _ = std::fs::remove_file(&dir);
        result
    }

    fn crc(bytes: &[u8]) -> u64 {
        bytes.iter().fold(0xcbf29ce484222325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100000001b3))
    }

    const MS: u64 = 1_000_000;
    const Z: (&str, InputKind) = ("z", InputKind::Vector { dims: 2 });

    #[test]
    fn topics_name_inputs_by_their_last_part() {
        assert!(names_input("z", "z"));
        assert!(names_input("/z", "z"));
        assert!(names_input("/etl/z", "z"));
        assert!(!names_input("/etl/zz", "z"));
        assert!(!names_input("/z/image", "z"));
    }

    #[test]
    fn two_inputs_frame_by_frame_beside_other_topics() {
        let times = [0, 100 * MS, 200 * MS];
        let image = Topic {
            topic: "/camera/image_raw",
            schema: "sensor_msgs/msg/Image",
            messages: vec![(50 * MS, vec![1, 2, 3])],
        };
        let bytes = log(&[vectors("/etl/z", &times, 2, 0.0), vectors("/etl/w", &times, 1, 10.0), image]);
        let frames = read(&bytes, &[Z, ("w", InputKind::Scalar)], None).unwrap();
        assert_eq!(frames.len(), 3);
        assert_eq!(frames[1], (0, vec![1.0, 1.1, 11.0]));
    }

    #[test]
    fn a_rate_places_frames_in_time_and_counts_the_missing() {
        // 10 Hz with 3 ms of jitter; two frames dropped before the fourth.
        let bytes = log(&[vectors("z", &[0, 103 * MS, 198 * MS, 501 * MS], 2, 0.0)]);
        let frames = read(&bytes, &[Z], Some(10.0)).unwrap();
        let missing: Vec<u64> = frames.iter().map(|f| f.0).collect();
        assert_eq!(missing, [0, 0, 0, 2]);
        // Without a rate every message is a frame, one after the other.
        assert!(read(&bytes, &[Z], None).unwrap().iter().all(|f| f.0 == 0));
        // Faster than the rate; a gap too long; time going backwards.
        let fast = log(&[vectors("z", &[0, 40 * MS], 2, 0.0)]);
        assert!(read(&fast, &[Z], Some(10.0)).unwrap_err().contains("runs faster"));
        let long = log(&[vectors("z", &[0, 3600 * 1000 * MS], 2, 0.0)]);
        assert!(read(&long, &[Z], Some(10.0)).unwrap_err().contains("split the log"));
        let backwards = write_log(&[vectors("z", &[100 * MS, 0], 2, 0.0)], false, true);
        assert!(read(&backwards, &[Z], None).unwrap_err().contains("out of order"));
    }

    #[test]
    fn every_way_a_log_does_not_fit_is_a_located_error() {
        let times = [0, 100 * MS];
        let none = log(&[vectors("/etl/y", &times, 2, 0.0)]);
        assert_eq!(
            read(&none, &[Z], None).unwrap_err(),
            "no topic for input `z` (a topic `z`, `/z` or ending in `/z`); the log's topics: /etl/y"
        );
        let two = log(&[vectors("/a/z", &times, 2, 0.0), vectors("/b/z", &times, 2, 0.0)]);
        assert!(read(&two, &[Z], None).unwrap_err().contains("two topics match input `z`"));
        let image = Topic { topic: "/z", schema: "sensor_msgs/msg/Image", messages: vec![(0, vec![0, 1, 0, 0])] };
        assert!(read(&log(&[image]), &[Z], None).unwrap_err().contains("carries sensor_msgs/msg/Image"));
        let wide = log(&[vectors("/z", &times, 3, 0.0)]);
        assert!(read(&wide, &[Z], None).unwrap_err().contains("layout has shape [3]"));
        let apart = log(&[vectors("/z", &times, 2, 0.0), vectors("/w", &[0, 150 * MS], 1, 0.0)]);
        let err = read(&apart, &[Z, ("w", InputKind::Scalar)], None).unwrap_err();
        assert!(err.contains("must share their log times"), "{err}");
        let short = log(&[vectors("/z", &times, 2, 0.0), vectors("/w", &times[..1], 1, 0.0)]);
        assert!(read(&short, &[Z, ("w", InputKind::Scalar)], None).unwrap_err().contains("more message(s)"));
    }

    #[test]
    fn cut_and_corrupted_files_are_errors_not_panics() {
        let good = log(&[vectors("/etl/z", &[0, 100 * MS, 200 * MS], 2, 0.0)]);
        for cut in (0..good.len()).step_by(7) {
            let _ = read(&good[..cut], &[Z], Some(10.0));
        }
        assert!(read(&good[..good.len() / 2], &[Z], None).is_err());
        corrupt_every_byte(&good);
        // Uncompressed: the corruption reaches the messages themselves.
        corrupt_every_byte(&write_log(&[vectors("/etl/z", &[0, 100 * MS, 200 * MS], 2, 0.0)], true, false));
        assert!(read(b"not an mcap file at all", &[Z], None).unwrap_err().contains("not a readable MCAP"));
    }

    /// Every byte of `good` flipped in turn, and patterns written over it:
    /// reading never panics (whatever it returns).
    fn corrupt_every_byte(good: &[u8]) {
        let mut rng = 0x2545F4914F6CDD1Du64;
        for at in 0..good.len() {
            for _ in 0..3 {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                let mut bad = good.to_vec();
                bad[at] = match rng % 3 {
                    0 => !bad[at],
                    1 => 0xff,
                    _ => rng as u8,
                };
                let _ = read(&bad, &[Z], Some(10.0));
            }
        }
    }
}
