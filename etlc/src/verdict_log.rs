//! `etlc run --mcap-out`: the monitor's values as an MCAP log, to open beside
//! the robot's own log (Foxglove opens several files as one timeline).
//!
//! Each spec's final `ρ(t)` is a `std_msgs/msg/Float32` on `/etl/rho/<spec>`,
//! logged at frame `t`'s time: the trace's log time for an MCAP trace, else
//! `t / rate` from the spec's `rate`. A violation is where the value goes
//! below 0. The file is written as the run goes and renamed into place at its
//! end, so a failed run leaves no half-written log under the name.

use std::collections::{BTreeMap, VecDeque};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The ROS 2 message each value is: its type and definition.
const FLOAT32: (&str, &str) = ("std_msgs/msg/Float32", "float32 data\n");

/// Where a frame's time comes from.
#[derive(Clone, Copy, Debug)]
pub enum Clock {
    /// The trace's own log times (an MCAP trace).
    Log,
    /// `t / rate` seconds, the rate in millihertz as the table holds it (so
    /// the times are exact nanoseconds, not float quotients).
    RateMillihz(u32),
}

/// A log of final values being written.
pub struct VerdictLog {
    writer: mcap::Writer<BufWriter<File>>,
    /// One channel per spec, in table order.
    channels: Vec<u16>,
    clock: Clock,
    /// Recent frames' times `(t, ns)`, ascending: values arrive at most the
    /// largest delay after their frame, so that many are kept.
    times: VecDeque<(usize, u64)>,
    keep: usize,
    sequence: u32,
    temporary: PathBuf,
    output: PathBuf,
}

impl VerdictLog {
    /// Starts the log of `specs` at `output`, keeping the times of the last
    /// `max_delay + 1` frames.
    ///
    /// # Errors
    /// The file cannot be created.
    pub fn create(output: &Path, specs: &[&str], clock: Clock, max_delay: usize) -> Result<VerdictLog, String> {
        let temporary = crate::output::temporary_beside(output);
        let fail = |e: &dyn std::fmt::Display| format!("cannot write `{}`: {e}", output.display());
        let file = File::create(&temporary).map_err(|e| fail(&e))?;
        let mut writer =
            mcap::WriteOptions::new().profile("ros2").create(BufWriter::new(file)).map_err(|e| fail(&e))?;
        let schema = writer.add_schema(FLOAT32.0, "ros2msg", FLOAT32.1.as_bytes()).map_err(|e| fail(&e))?;
        let mut channels = Vec::with_capacity(specs.len());
        for spec in specs {
            let topic = format!("/etl/rho/{spec}");
            channels.push(writer.add_channel(schema, &topic, "cdr", &BTreeMap::new()).map_err(|e| fail(&e))?);
        }
        Ok(VerdictLog {
            writer,
            channels,
            clock,
            times: VecDeque::new(),
            keep: max_delay + 1,
            sequence: 0,
            temporary,
            output: output.to_path_buf(),
        })
    }

    /// Frame `t` was read, with log time `log_ns` if the trace has times.
    pub fn frame(&mut self, t: usize, log_ns: Option<u64>) {
        let ns = match self.clock {
            Clock::Log => log_ns.unwrap_or(0),
            Clock::RateMillihz(millihz) => {
                let ns = t as u128 * 1_000_000_000_000 / u128::from(millihz.max(1));
                u64::try_from(ns).unwrap_or(u64::MAX)
            }
        };
        if self.times.len() == self.keep {
            self.times.pop_front();
        }
        self.times.push_back((t, ns));
    }

    /// Spec `spec`'s final `ρ(t)`.
    ///
    /// # Errors
    /// A failed write.
    pub fn value(&mut self, spec: usize, t: usize, rho: f32) -> Result<(), String> {
        let at = self.times.binary_search_by_key(&t, |&(t, _)| t).map(|i| self.times[i].1);
        // Every value's frame is among the kept ones (see `keep`); were it
        // not, frame t's time would be unknown: say so rather than guess.
        let ns = at.map_err(|_| format!("no time kept for frame {t} (a bug: values come within the delay)"))?;
        let mut data = vec![0, 1, 0, 0];
        data.extend(rho.to_le_bytes());
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[spec],
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| format!("cannot write `{}`: {e}", self.output.display()))
    }

    /// Ends the log and puts it in place.
    ///
    /// # Errors
    /// A failed write or rename (the temporary file is removed).
    pub fn finish(mut self) -> Result<(), String> {
        let result = self
            .writer
            .finish()
            .map_err(|e| e.to_string())
            .and_then(|_| std::fs::rename(&self.temporary, &self.output).map_err(|e| e.to_string()));
        if result.is_err() {
            let _ = std::fs::remove_file(&self.temporary);
        }
        result.map_err(|e| format!("cannot write `{}`: {e}", self.output.display()))
    }

    /// Drops the log without putting it in place (a failed run).
    pub fn abandon(self) {
        let temporary = self.temporary.clone();
        drop(self);
        let _ = std::fs::remove_file(temporary);
    }
}
