//! CSV traces: a header of column names, then one row per frame; scalar
//! inputs by column name, read a row at a time.
//!
//! What a user may expect is accepted — a UTF-8 byte-order mark, CRLF line
//! ends, spaces around cells, cells in double quotes, blank lines, columns
//! no input reads — and everything else is an error naming the line and the
//! column: a missing or extra cell, a cell that is not a number, an input's
//! column given twice, a `t` column that does not count the frames 0, 1, 2, …

use etl_runtime::table::InputKind;
use std::io::{self, BufRead};
use std::path::Path;

/// The rows of a CSV trace, one frame each.
pub(super) struct CsvRows {
    lines: io::Lines<io::BufReader<std::fs::File>>,
    /// 1-based number of the line read last.
    line_no: usize,
    /// The line of the frame read last.
    frame_line: Option<usize>,
    /// Each input's column, in input order, and its name.
    picks: Vec<(usize, String)>,
    /// The `t` column, if there is one: it must count the frames.
    t_column: Option<usize>,
    /// Cells per row (the header's).
    cells: usize,
    /// Frames read so far (the `t` the next row must have).
    frames: u64,
}

/// A cell as written, without the spaces and the double quotes around it.
fn unquote(cell: &str) -> &str {
    let cell = cell.trim();
    cell.strip_prefix('"').and_then(|c| c.strip_suffix('"')).map_or(cell, str::trim)
}

impl CsvRows {
    pub(super) fn open(path: &Path, inputs: &[(String, InputKind)]) -> Result<CsvRows, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("cannot open `{}`: {e}", path.display()))?;
        let mut rows = CsvRows {
            lines: io::BufReader::new(file).lines(),
            line_no: 0,
            frame_line: None,
            picks: vec![],
            t_column: None,
            cells: 0,
            frames: 0,
        };
        let header = rows.next_line()?.ok_or("the CSV file is empty")?;
        let header = header.strip_prefix('\u{feff}').unwrap_or(&header).to_string();
        let columns: Vec<&str> = header.split(',').map(unquote).collect();
        rows.cells = columns.len();
        for (name, kind) in inputs {
            if *kind != InputKind::Scalar {
                return Err(format!(
                    "input `{name}` is an embedding; CSV traces hold scalar inputs only (use .npy or .npz)"
                ));
            }
            let mut at = columns.iter().enumerate().filter(|(_, c)| *c == name).map(|(i, _)| i);
            let c =
                at.next().ok_or_else(|| format!("the CSV has no column `{name}` (columns: {})", columns.join(", ")))?;
            if let Some(again) = at.next() {
                return Err(format!(
                    "line {}: column `{name}` appears twice (columns {} and {}): which one is the input?",
                    rows.line_no,
                    c + 1,
                    again + 1
                ));
            }
            rows.picks.push((c, name.clone()));
        }
        if !inputs.iter().any(|(n, _)| n == "t") {
            rows.t_column = columns.iter().position(|c| *c == "t");
        }
        Ok(rows)
    }

    /// The next line that is not blank.
    fn next_line(&mut self) -> Result<Option<String>, String> {
        for line in self.lines.by_ref() {
            self.line_no += 1;
            let line = line.map_err(|e| format!("line {}: cannot read: {e}", self.line_no))?;
            if !line.trim().is_empty() {
                return Ok(Some(line));
            }
        }
        Ok(None)
    }

    /// Reads the next row into `out`, one float per input: `false` at the end.
    pub(super) fn next_row(&mut self, out: &mut [f32]) -> Result<bool, String> {
        let Some(line) = self.next_line()? else { return Ok(false) };
        let n = self.line_no;
        let cells: Vec<&str> = line.split(',').map(unquote).collect();
        if cells.len() != self.cells {
            return Err(format!("line {n}: {} cells, but the header names {} columns", cells.len(), self.cells));
        }
        if let Some(c) = self.t_column {
            let t = cells[c];
            if t.parse::<u64>().ok() != Some(self.frames) {
                return Err(format!(
                    "line {n}, column {} (`t`): `{t}` where frame {} was expected; the t column must count the frames 0, 1, 2, … (leave it out to number them by row)",
                    c + 1,
                    self.frames
                ));
            }
        }
        for ((c, name), slot) in self.picks.iter().zip(out.iter_mut()) {
            let cell = cells[*c];
            *slot =
                cell.parse().map_err(|_| format!("line {n}, column {} (`{name}`): `{cell}` is not a number", c + 1))?;
        }
        self.frames += 1;
        self.frame_line = Some(n);
        Ok(true)
    }

    /// The line of the row read last.
    pub(super) fn line(&self) -> Option<usize> {
        self.frame_line
    }
}
