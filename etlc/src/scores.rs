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
    /// Rows not yet written, from row `written` on.
    open: VecDeque<Row>,
    written: usize,
    /// The first row's values, once written (for the ρ(0) summary).
    first: Option<Vec<f32>>,
    /// The first write error other than a closed pipe (a reader that stopped
    /// early, as `head` does, is not a failure).
    error: Option<io::Error>,
    closed: bool,
}

struct Row {
    /// ρ(t) per spec; NaN until set, and for ever in a rejected frame's row.
    values: Vec<f32>,
    /// Specs still to deliver (0: final).
    missing: usize,
}

impl<'w> ScoreCsv<'w> {
    /// Starts the CSV with its header.
    pub fn new(out: &'w mut dyn Write, names: &[&str]) -> ScoreCsv<'w> {
        let mut csv = ScoreCsv {
            w: io::BufWriter::new(out),
            specs: names.len(),
            open: VecDeque::new(),
            written: 0,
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
        self.written + self.open.len()
    }

    /// Begins the row of an accepted frame: its scores come with [`ScoreCsv::set`].
    pub fn open_row(&mut self) {
        self.open.push_back(Row { values: vec![f32::NAN; self.specs], missing: self.specs });
    }

    /// The row of a rejected frame: final at once, with empty cells.
    pub fn missing_row(&mut self) {
        self.open.push_back(Row { values: vec![f32::NAN; self.specs], missing: 0 });
        self.flush_final();
    }

    /// ρ(t) of spec `spec`; rows are written once all their scores are in.
    /// A `t` before the open rows, or past them, is ignored (the monitor
    /// delivers each once, in order, for frames begun).
    pub fn set(&mut self, spec: usize, t: usize, rho: f32) {
        if let Some(row) = t.checked_sub(self.written).and_then(|i| self.open.get_mut(i))
            && let Some(slot) = row.values.get_mut(spec)
            && slot.is_nan()
        {
            *slot = rho;
            row.missing -= 1;
        }
        self.flush_final();
    }

    fn flush_final(&mut self) {
        while self.open.front().is_some_and(|r| r.missing == 0) {
            let row = self.open.pop_front().expect("a front row");
            let mut line = self.written.to_string();
            for v in &row.values {
                line.push(',');
                // NaN is a rejected frame's: an empty cell (numpy and pandas read it as missing).
                if !v.is_nan() {
                    line.push_str(&v.to_string());
                }
            }
            line.push('\n');
            self.write(line.as_bytes());
            if self.written == 0 {
                self.first = Some(row.values);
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

#[cfg(test)]
mod tests {
    use super::*;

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
