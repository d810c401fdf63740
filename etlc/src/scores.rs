//! The CSV that `etlc run` and `etlc eval` print: `t,spec1,spec2,…`, one row
//! per frame, ρ(t) of each spec, an empty cell where a frame was rejected.
//! Rows are written as they become final, so the monitor's output needs no
//! memory beyond the rows still open (at most the largest delay + 1).

use std::collections::VecDeque;
use std::io::{self, Write};

/// A CSV of scores being written.
pub struct ScoreCsv<'w> {
    w: io::BufWriter<&'w mut dyn Write>,
    specs: usize,
    /// Rows not yet written, from row `written` on: for each, the specs still
    /// to deliver (0: final) ...
    missing: VecDeque<usize>,
    /// ... and its ρ(t) per spec, `specs` values per row from `values[head]`
    /// on (NaN until set, and for ever in a rejected frame's row). Flat, so
    /// that a row costs no allocation; compacted when half is written rows.
    values: Vec<f32>,
    head: usize,
    written: usize,
    /// The line being written (reused).
    line: Vec<u8>,
    /// The first row's values, once written (for the ρ(0) summary).
    first: Option<Vec<f32>>,
    /// The first write error other than a closed pipe (a reader that stopped
    /// early, as `head` does, is not a failure).
    error: Option<io::Error>,
    closed: bool,
}

impl<'w> ScoreCsv<'w> {
    /// Starts the CSV with its header.
    pub fn new(out: &'w mut dyn Write, names: &[&str]) -> ScoreCsv<'w> {
        let mut csv = ScoreCsv {
            w: io::BufWriter::new(out),
            specs: names.len(),
            missing: VecDeque::new(),
            values: Vec::new(),
            head: 0,
            written: 0,
            line: Vec::new(),
            first: None,
            error: None,
            closed: false,
        };
        let header = format!("t,{}\n", names.join(","));
        csv.write(header.as_bytes());
        csv
    }

    /// Rows begun so far (the next row's `t`).
    pub fn rows(&self) -> usize {
        self.written + self.missing.len()
    }

    /// Begins the row of an accepted frame: its scores come with [`ScoreCsv::set`].
    pub fn open_row(&mut self) {
        self.missing.push_back(self.specs);
        self.values.extend(std::iter::repeat_n(f32::NAN, self.specs));
    }

    /// The row of a rejected frame: final at once, with empty cells.
    pub fn missing_row(&mut self) {
        self.missing.push_back(0);
        self.values.extend(std::iter::repeat_n(f32::NAN, self.specs));
        self.flush_final();
    }

    /// ρ(t) of spec `spec`; rows are written once all their scores are in.
    /// A `t` before the open rows, or past them, is ignored (the monitor
    /// delivers each once, in order, for frames begun).
    pub fn set(&mut self, spec: usize, t: usize, rho: f32) {
        let Some(row) = t.checked_sub(self.written).filter(|&i| i < self.missing.len() && spec < self.specs) else {
            return;
        };
        let slot = &mut self.values[self.head + row * self.specs + spec];
        if slot.is_nan() {
            *slot = rho;
            self.missing[row] -= 1;
            if row == 0 {
                self.flush_final();
            }
        }
    }

    fn flush_final(&mut self) {
        while self.missing.front() == Some(&0) {
            self.missing.pop_front();
            let mut line = std::mem::take(&mut self.line);
            line.clear();
            push_decimal(&mut line, self.written);
            let row = &self.values[self.head..self.head + self.specs];
            for v in row {
                line.push(b',');
                // NaN is a rejected frame's: an empty cell (numpy and pandas read it as missing).
                if !v.is_nan() {
                    // Writing into a Vec cannot fail.
                    let _ = write!(line, "{v}");
                }
            }
            line.push(b'\n');
            if self.written == 0 {
                self.first = Some(row.to_vec());
            }
            self.write(&line);
            self.line = line;
            self.head += self.specs;
            if self.head * 2 > self.values.len() {
                self.values.drain(..self.head);
                self.head = 0;
            }
            self.written += 1;
        }
    }

    fn write(&mut self, bytes: &[u8]) {
        if self.closed {
            return;
        }
        if let Err(e) = self.w.write_all(bytes) {
            self.closed = true;
            if e.kind() != io::ErrorKind::BrokenPipe {
                self.error = Some(e);
            }
        }
    }

    /// Flushes; returns the number of rows and the first row's scores.
    ///
    /// # Errors
    /// The first write error (a closed pipe is not one).
    pub fn finish(mut self) -> io::Result<(usize, Option<Vec<f32>>)> {
        if !self.closed
            && let Err(e) = self.w.flush()
            && e.kind() != io::ErrorKind::BrokenPipe
        {
            self.error = Some(e);
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok((self.written, self.first.take())),
        }
    }
}

/// `n` in decimal, as `Display` writes it, without the formatting machinery
/// (a tenth of a row's cost on a scalar trace).
fn push_decimal(line: &mut Vec<u8>, mut n: usize) {
    let mut digits = [0u8; 20];
    let mut at = digits.len();
    loop {
        at -= 1;
        digits[at] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    line.extend_from_slice(&digits[at..]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_displays() {
        for n in [0, 7, 10, 99, 100, 12345, usize::MAX] {
            let mut s = Vec::new();
            push_decimal(&mut s, n);
            assert_eq!(s, n.to_string().as_bytes());
        }
    }

    #[test]
    fn rows_are_written_when_every_spec_has_scored_them() {
        let mut out = Vec::new();
        let mut csv = ScoreCsv::new(&mut out, &["a", "b"]);
        csv.open_row();
        csv.open_row();
        csv.set(0, 0, 1.0);
        csv.set(0, 1, 2.0);
        assert_eq!(csv.written, 0, "b has not scored t = 0");
        csv.set(1, 0, -1.0);
        csv.missing_row();
        assert_eq!(csv.written, 1, "t = 1 waits for b; the rejected t = 2 after it");
        csv.set(1, 1, 0.5);
        assert_eq!(csv.finish().unwrap(), (3, Some(vec![1.0, -1.0])));
        assert_eq!(String::from_utf8(out).unwrap(), "t,a,b\n0,1,-1\n1,2,0.5\n2,,\n");
    }
}
