//! `etl._etl`: the Rust half of the `etl` Python package (python/etl wraps
//! it). Tables are compiled by `etl-compiler` and run by `etl-runtime`, the
//! same code as `etlc`, so a `Monitor.run` over an array gives `etlc run`'s
//! values bit for bit; errors are Python exceptions, never a crash of the
//! interpreter (a bad frame raises [`FrameError`] and is counted, as the Rust
//! monitor counts it).

use etl_compiler::diagnostic::render;
use etl_runtime::table::SpecId;
use etl_runtime::{MonitorTable, Options};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use ouroboros::self_referencing;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};

create_exception!(
    _etl,
    SpecError,
    PyValueError,
    "A spec that does not compile; the message is the rendered diagnostic."
);
create_exception!(_etl, TableError, PyValueError, "Bytes that are not a valid monitor table.");
create_exception!(
    _etl,
    FrameError,
    PyValueError,
    "A frame the monitor rejects (wrong length, non-finite values); it is counted."
);

/// A compiled monitor table: the words `etlc compile` writes, validated.
#[pyclass(frozen, module = "etl")]
struct Table {
    words: Vec<u32>,
    /// Spec names, in table order.
    names: Vec<String>,
    /// What the getters report, read once when the table was validated.
    frame_len: usize,
    delays: Vec<u32>,
    inputs: Vec<(String, Vec<u32>)>,
    state_words: (usize, usize),
    layout_fingerprint: u32,
    /// Each node's text if it is a comparison (`Table.comparison`, asked
    /// once per verdict record by a subscriber).
    comparisons: Vec<Option<String>>,
}

impl Table {
    /// Validates `words` and reads what the getters report.
    fn from_words(words: Vec<u32>) -> PyResult<Table> {
        use etl_runtime::table::{InputId, InputKind};
        let t = Table::validated(&words)?;
        let specs = (0..t.spec_count()).map(|s| t.spec(SpecId(s as u32)));
        let (names, delays) = specs.map(|spec| (spec.name.to_string(), spec.delay)).unzip();
        let inputs = (0..t.input_count())
            .map(|i| {
                let input = t.input(InputId(i as u32));
                let shape = match input.kind {
                    InputKind::Scalar => vec![],
                    InputKind::Vector { dims } => vec![dims],
                    InputKind::Patches { patches, dims } => vec![patches, dims],
                };
                (input.name.to_string(), shape)
            })
            .collect();
        let (frame_len, state_words) = (t.frame_len(), (t.state_words(), t.state_words_with_early()));
        let layout_fingerprint = t.layout_fingerprint();
        let comparisons = (0..t.node_count() as u32)
            .map(etl_runtime::table::NodeId)
            .map(|n| {
                matches!(t.node(n), etl_runtime::table::Op::Cmp { .. })
                    .then(|| etl_compiler::dump::comparison_text(&t, n))
            })
            .collect();
        Ok(Table { names, delays, inputs, frame_len, state_words, layout_fingerprint, comparisons, words })
    }

    fn validated(words: &[u32]) -> PyResult<MonitorTable<'_>> {
        let (t, _) =
            MonitorTable::from_bytes(bytemuck::cast_slice(words)).map_err(|e| TableError::new_err(e.to_string()))?;
        Ok(t)
    }
}

#[pymethods]
impl Table {
    /// Reads a table `etlc compile` wrote.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Table> {
        let bytes = std::fs::read(&path).map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
        if !bytes.len().is_multiple_of(4) {
            return Err(TableError::new_err(format!("{}: not whole 32-bit words", path.display())));
        }
        Table::from_words(bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
    }

    /// From the bytes of a table.
    #[staticmethod]
    fn from_bytes(bytes: &[u8]) -> PyResult<Table> {
        if !bytes.len().is_multiple_of(4) {
            return Err(TableError::new_err("not whole 32-bit words"));
        }
        Table::from_words(bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
    }

    /// Writes the table (the bytes `etlc compile` writes).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        std::fs::write(&path, self.to_bytes()).map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))
    }

    /// The table's bytes (little-endian words).
    fn to_bytes(&self) -> Vec<u8> {
        self.words.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    /// What `etlc dump` prints.
    fn dump(&self) -> PyResult<String> {
        Ok(etl_compiler::dump::dump(&Table::validated(&self.words)?))
    }

    /// Spec names, in table order.
    #[getter]
    fn specs(&self) -> Vec<String> {
        self.names.clone()
    }

    /// Floats per frame.
    #[getter]
    fn frame_len(&self) -> usize {
        self.frame_len
    }

    /// The inputs in frame order: `(name, shape)` — `()` for a scalar,
    /// `(dims,)` for an embedding, `(patches, dims)` for a patch set — the
    /// keys and row shapes `Monitor.run` takes in a dict.
    #[getter]
    fn inputs(&self) -> Vec<(String, Vec<u32>)> {
        self.inputs.clone()
    }

    /// Each spec's delay: frames after `t` at which `ρ(spec, t)` is final.
    #[getter]
    fn delays(&self) -> Vec<u32> {
        self.delays.clone()
    }

    /// Words of monitor state, without and with early verdicts.
    #[getter]
    fn state_words(&self) -> (usize, usize) {
        self.state_words
    }

    /// The inputs' layout fingerprint (docs/TRANSPORT.md): what a publisher
    /// puts in each `FrameHeader.layout` so the monitor refuses frames
    /// encoded for another spec; `etlc dump` prints it.
    #[getter]
    fn layout_fingerprint(&self) -> u32 {
        self.layout_fingerprint
    }

    /// The comparison node `node` as a spec writes it (`cos(z, taxi) <= 0.25`):
    /// what a `VerdictRecord.witness_node` names. `None` if `node` is not a
    /// comparison of this table.
    fn comparison(&self, node: u32) -> Option<String> {
        self.comparisons.get(node as usize).cloned().flatten()
    }

    fn __repr__(&self) -> String {
        format!("<etl.Table specs={:?} frame_len={}>", self.names, self.frame_len)
    }
}

/// One verdict: `ρ(spec, t)` if final, else bounds `[lo, hi]` whose sign is already certain.
#[pyclass(frozen, get_all, module = "etl")]
struct Verdict {
    /// The spec's name (one string object per spec, shared by its verdicts).
    spec: Py<PyString>,
    /// The time the verdict is about.
    t: u64,
    /// The frame after which it was given.
    frame: u64,
    lo: f32,
    hi: f32,
    /// Final (`lo == hi == ρ`) or early.
    is_final: bool,
    /// With witnesses: the frame of the comparison the value comes from.
    witness_frame: Option<u64>,
}

#[pymethods]
impl Verdict {
    /// `ρ(spec, t)` of a final verdict, else `None`.
    #[getter]
    fn rho(&self) -> Option<f32> {
        self.is_final.then_some(self.lo)
    }

    fn __repr__(&self) -> String {
        let kind = if self.is_final { "final" } else { "early" };
        let spec = Python::attach(|py| self.spec.bind(py).to_string());
        format!("<etl.Verdict {spec} t={} frame={} {kind} [{}, {}]>", self.t, self.frame, self.lo, self.hi)
    }
}

/// The Rust monitor with the storage it borrows: the table's words and the
/// state, owned here.
#[self_referencing]
struct Running {
    words: Vec<u32>,
    state: Vec<u32>,
    #[borrows(words, mut state)]
    #[not_covariant]
    monitor: etl_runtime::Monitor<'this, 'this>,
}

/// A monitor over a table: frames in, verdicts out.
#[pyclass(module = "etl")]
struct Monitor {
    running: Running,
    names: Vec<String>,
    /// The names as Python strings, made once.
    spec_names: Vec<Py<PyString>>,
    frame_len: usize,
}

impl Monitor {
    fn verdict(&self, py: Python<'_>, v: etl_runtime::Verdict) -> Verdict {
        let spec = match self.spec_names.get(v.spec.index()) {
            Some(name) => name.clone_ref(py),
            None => PyString::new(py, "").unbind(),
        };
        Verdict {
            spec,
            t: v.t,
            frame: v.frame,
            lo: v.lo,
            hi: v.hi,
            is_final: v.is_final,
            witness_frame: v.witness.and_then(|w| w.frame()),
        }
    }
}

/// `array` as a C-contiguous float32 numpy array: anything
/// `numpy.ascontiguousarray(_, "float32")` takes, and such an array as it is
/// (no copy).
fn contiguous<'py>(array: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArrayDyn<'py, f32>> {
    // The common case first, without a call into numpy: a float32 array
    // (a row of a trace array, say) that is already contiguous.
    if let Ok(a) = array.cast::<numpy::PyArrayDyn<f32>>()
        && a.is_c_contiguous()
        && let Ok(view) = a.try_readonly()
    {
        return Ok(view);
    }
    let py = array.py();
    py.import("numpy")?
        .call_method1("ascontiguousarray", (array, "float32"))
        .map_err(|e| PyValueError::new_err(format!("expected floats (numpy.ascontiguousarray(_, float32)): {e}")))?
        .extract()
}

/// The floats of `array`, row-major ([`contiguous`]).
fn floats(array: &Bound<'_, PyAny>) -> PyResult<Vec<f32>> {
    Ok(contiguous(array)?.as_slice()?.to_vec())
}

/// A trace's frames: an array `(n, frame_len)` (`(n,)` for one float per
/// frame), or `{input name: array}` with `n` rows each — `(n,)` for a scalar,
/// `(n, dims)` for an embedding, `(n, patches, dims)` for a patch set —
/// laid out in the table's frame order.
fn trace_floats(table: &MonitorTable<'_>, trace: &Bound<'_, PyAny>) -> PyResult<Vec<f32>> {
    let Ok(columns) = trace.cast::<PyDict>() else { return floats(trace) };
    let inputs: Vec<_> = (0..table.input_count()).map(|i| table.input(etl_runtime::table::InputId(i as u32))).collect();
    for key in columns.keys() {
        let name: String = key.extract()?;
        if !inputs.iter().any(|i| i.name == name) {
            return Err(PyValueError::new_err(format!("the table has no input `{name}`")));
        }
    }
    let mut rows: Option<usize> = None;
    let mut parts = Vec::with_capacity(inputs.len());
    for input in &inputs {
        let column = columns
            .get_item(input.name)?
            .ok_or_else(|| PyValueError::new_err(format!("no array for input `{}`", input.name)))?;
        let data = floats(&column)?;
        let width = input.kind.len();
        if width == 0 || !data.len().is_multiple_of(width) {
            return Err(PyValueError::new_err(format!(
                "input `{}`: {} floats are not rows of {width}",
                input.name,
                data.len()
            )));
        }
        let n = data.len() / width;
        match rows {
            Some(m) if m != n => {
                return Err(PyValueError::new_err(format!("input `{}` has {n} rows, the others {m}", input.name)));
            }
            _ => rows = Some(n),
        }
        parts.push((input.offset, width, data));
    }
    let (n, frame_len) = (rows.unwrap_or(0), table.frame_len());
    let mut out = vec![0.0f32; n * frame_len];
    for (offset, width, data) in parts {
        for (row, chunk) in data.chunks_exact(width).enumerate() {
            out[row * frame_len + offset..row * frame_len + offset + width].copy_from_slice(chunk);
        }
    }
    Ok(out)
}

#[pymethods]
impl Monitor {
    /// A fresh monitor; `early` adds early verdicts, `witnesses` the frame
    /// each final verdict comes from.
    #[new]
    #[pyo3(signature = (table, early = false, witnesses = false))]
    fn new(table: &Table, early: bool, witnesses: bool) -> PyResult<Monitor> {
        let options = Options { early, witnesses };
        let frame_len = table.frame_len;
        let state = vec![0u32; Table::validated(&table.words)?.state_words_for(options)];
        let running = RunningTryBuilder {
            words: table.words.clone(),
            state,
            monitor_builder: |words: &Vec<u32>, state: &mut Vec<u32>| {
                let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words))
                    .map_err(|e| TableError::new_err(e.to_string()))?;
                etl_runtime::Monitor::with_options(t, state, options).map_err(|e| PyValueError::new_err(e.to_string()))
            },
        }
        .try_build()?;
        let spec_names = Python::attach(|py| table.names.iter().map(|n| PyString::new(py, n).unbind()).collect());
        Ok(Monitor { running, names: table.names.clone(), spec_names, frame_len })
    }

    /// Feeds one frame (every input's floats, in declaration order); returns
    /// the verdicts that became final (and, with `early`, the early ones).
    ///
    /// Raises `FrameError` for a frame the monitor rejects; it is counted in
    /// `stats` and the monitor's state is as it was.
    fn step(&mut self, frame: &Bound<'_, PyAny>) -> PyResult<Vec<Verdict>> {
        let py = frame.py();
        // A list or tuple of floats as it is (no numpy round trip), else an array.
        let listed: Option<Vec<f32>> = if frame.is_instance_of::<PyList>() || frame.is_instance_of::<PyTuple>() {
            frame.extract().ok()
        } else {
            None
        };
        let array;
        let frame = match &listed {
            Some(floats) => floats.as_slice(),
            None => {
                array = contiguous(frame)?;
                array.as_slice()?
            }
        };
        let got: Result<Vec<etl_runtime::Verdict>, String> =
            self.running.with_monitor_mut(|m| m.step(frame).map(|v| v.collect()).map_err(|e| e.to_string()));
        let got = got.map_err(FrameError::new_err)?;
        Ok(got.into_iter().map(|v| self.verdict(py, v)).collect())
    }

    /// Ends the trace: the remaining final verdicts.
    fn finish(&mut self, py: Python<'_>) -> Vec<Verdict> {
        let got: Vec<etl_runtime::Verdict> = self.running.with_monitor_mut(|m| m.finish().collect());
        got.into_iter().map(|v| self.verdict(py, v)).collect()
    }

    /// Back to the start of a trace (after `finish`, or to drop the frames so far).
    fn reset(&mut self) {
        self.running.with_monitor_mut(|m| m.reset());
    }

    /// With `early`: the bounds `(lo, hi)` on `ρ(spec, t)` given the frames
    /// so far, for a time whose window is still open (or just closed: then
    /// `lo == hi`); `None` for other times, or without early verdicts.
    fn interval(&self, spec: &str, t: u64) -> PyResult<Option<(f32, f32)>> {
        let s = self
            .names
            .iter()
            .position(|n| n == spec)
            .ok_or_else(|| PyValueError::new_err(format!("no spec `{spec}`")))?;
        Ok(self.running.with_monitor(|m| m.interval(SpecId(s as u32), t)).map(|r| (r.lo, r.hi)))
    }

    /// `(frames accepted, frames rejected)`.
    #[getter]
    fn stats(&self) -> (u64, u64) {
        let s = self.running.with_monitor(|m| m.stats());
        (s.frames, s.rejected)
    }

    /// Every `ρ(spec, t)` of a whole trace — an array `(n, frame_len)` (or
    /// `(n,)` for one float per frame), or `{input name: array of n rows}` —
    /// as `{spec: float32 array of n}`, from a fresh start (the monitor is
    /// reset first and finished after).
    ///
    /// Raises `FrameError` naming the first frame the monitor rejects.
    fn run<'py>(&mut self, py: Python<'py>, trace: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let data = self.running.with_monitor(|m| trace_floats(m.table(), trace))?;
        let frame_len = self.frame_len.max(1);
        if !data.len().is_multiple_of(frame_len) {
            return Err(FrameError::new_err(format!("{} floats are not whole frames of {frame_len}", data.len())));
        }
        let n = data.len() / frame_len;
        let specs = self.names.len();
        let mut values = vec![vec![f32::NAN; n]; specs];
        let failed: Option<String> = self.running.with_monitor_mut(|m| {
            m.reset();
            let mut put = |v: etl_runtime::Verdict| {
                if let (Some(rho), Some(column)) = (v.rho(), values.get_mut(v.spec.index()))
                    && let Some(slot) = column.get_mut(v.t as usize)
                {
                    *slot = rho;
                }
            };
            for (i, frame) in data.chunks_exact(frame_len).enumerate() {
                match m.step(frame) {
                    Ok(verdicts) => verdicts.for_each(&mut put),
                    Err(e) => return Some(format!("frame {i}: {e}")),
                }
            }
            m.finish().for_each(&mut put);
            None
        });
        if let Some(e) = failed {
            return Err(FrameError::new_err(e));
        }
        let out = PyDict::new(py);
        for (name, column) in self.names.iter().zip(values) {
            out.set_item(name, PyArray1::from_vec(py, column))?;
        }
        Ok(out)
    }
}

/// The spec source and the directory its file names are relative to:
/// `source_or_path` is a path if it names an existing file.
fn spec_source(source_or_path: &str, dir: Option<PathBuf>) -> PyResult<(String, String, PathBuf)> {
    let path = Path::new(source_or_path);
    if !source_or_path.contains('\n') && path.is_file() {
        let src = std::fs::read_to_string(path).map_err(|e| PyOSError::new_err(format!("{source_or_path}: {e}")))?;
        let dir = dir.unwrap_or_else(|| path.parent().map(Path::to_path_buf).unwrap_or_default());
        Ok((src, source_or_path.to_string(), dir))
    } else {
        Ok((source_or_path.to_string(), "<spec>".to_string(), dir.unwrap_or_else(|| PathBuf::from("."))))
    }
}

/// Compiles a spec (its source, or the path of a `.etl` file) into a table;
/// `dir` is where its targets are read (the file's directory by default).
///
/// Raises `SpecError` with the rendered diagnostics.
#[pyfunction]
#[pyo3(signature = (source_or_path, dir = None))]
fn compile(source_or_path: &str, dir: Option<PathBuf>) -> PyResult<Table> {
    let (src, name, dir) = spec_source(source_or_path, dir)?;
    let words = etl_compiler::compile_source(&src, &dir).map_err(|d| SpecError::new_err(render(&name, &src, &d)))?;
    Table::from_words(words)
}

/// The checked program of a spec and a trace in its frame layout (the one
/// the lowered table gives it), for the reference evaluator.
fn program_and_trace(
    source_or_path: &str,
    trace: &Bound<'_, PyAny>,
    dir: Option<PathBuf>,
) -> PyResult<(etl_compiler::hir::Program, etl_compiler::trace::Trace)> {
    let (src, name, dir) = spec_source(source_or_path, dir)?;
    let program = etl_compiler::check_source(&src, &dir).map_err(|d| SpecError::new_err(render(&name, &src, &d)))?;
    let words = etl_compiler::lower::lower(&program).map_err(|d| SpecError::new_err(render(&name, &src, &d)))?;
    let data = trace_floats(&Table::validated(&words)?, trace)?;
    let frame_len = program.frame_len().max(1);
    if !data.len().is_multiple_of(frame_len) {
        return Err(FrameError::new_err(format!("{} floats are not whole frames of {frame_len}", data.len())));
    }
    Ok((program, etl_compiler::trace::Trace::from_frames(frame_len, data)))
}

/// Every `ρ(spec, t)` by the reference evaluator (the definitions, not the
/// monitor): `{spec: float32 array}`, over a trace as `Monitor.run` takes it.
#[pyfunction]
#[pyo3(signature = (source_or_path, trace, dir = None))]
fn evaluate<'py>(
    py: Python<'py>,
    source_or_path: &str,
    trace: &Bound<'py, PyAny>,
    dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let (program, trace) = program_and_trace(source_or_path, trace, dir)?;
    let values = etl_compiler::reference::evaluate_all(&program, &trace);
    let out = PyDict::new(py);
    for (spec, column) in program.specs.iter().zip(values) {
        out.set_item(&spec.name, PyArray1::from_vec(py, column))?;
    }
    Ok(out)
}

/// Why `ρ(spec, t)` has its value (the reference evaluator's explanation,
/// as `etlc explain --json` gives it): a dict with `spec`, `t`, `rho`,
/// `verdict`, `path` (the chain of sub-formulas), `witness` (the predicate
/// and frame at its end, or `None` with `no_witness` saying why) and `text`
/// (the chain as `etlc explain` prints it). Every spec's if `spec` is `None`.
#[pyfunction]
#[pyo3(signature = (source_or_path, trace, t = 0, spec = None, dir = None))]
fn explain<'py>(
    py: Python<'py>,
    source_or_path: &str,
    trace: &Bound<'py, PyAny>,
    t: usize,
    spec: Option<&str>,
    dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let (program, trace) = program_and_trace(source_or_path, trace, dir)?;
    let explanations = match spec {
        Some(wanted) => {
            let index = program
                .specs
                .iter()
                .position(|s| s.name == wanted)
                .ok_or_else(|| PyValueError::new_err(format!("no spec `{wanted}`")))?;
            vec![etl_compiler::reference::explain::explain(&program, index, &trace, t).map_err(PyValueError::new_err)?]
        }
        None => etl_compiler::reference::explain::explain_all(&program, &trace, t).map_err(PyValueError::new_err)?,
    };
    let json = py.import("json")?;
    let mut dicts = explanations
        .iter()
        .map(|e| {
            let form = serde_json::to_string(e).map_err(|x| PyValueError::new_err(x.to_string()))?;
            let d = json.call_method1("loads", (form,))?;
            d.set_item("text", e.to_string())?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    match (spec, dicts.pop()) {
        (Some(_), Some(one)) => Ok(one),
        (_, last) => Ok(pyo3::types::PyList::new(py, dicts.into_iter().chain(last))?.into_any()),
    }
}

/// An array's shape and floats ([`contiguous`]).
fn shaped(array: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, Vec<f32>)> {
    let a = contiguous(array)?;
    Ok((a.shape().to_vec(), a.as_slice()?.to_vec()))
}

/// Samples `(n, ...)` of `name`, one per row.
fn samples(name: &str, array: &Bound<'_, PyAny>) -> PyResult<etl_calibrate::Samples> {
    let (shape, data) = shaped(array)?;
    let len: usize = shape.iter().skip(1).product();
    if shape.len() < 2 || len == 0 {
        return Err(PyValueError::new_err(format!("{name}: expected an array (n, d) or (n, m, d), got {shape:?}")));
    }
    etl_calibrate::Samples::new(len, data).map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

/// A predicate's threshold by split conformal prediction, as `etlc
/// calibrate` computes it (docs/CALIBRATION.md): the calibration as a dict
/// (the JSON file's fields: `epsilon`, `alpha`, `guarantee`, the held-out
/// `report`, …), also written to `output` if given, for a spec's
/// `calibrated("file.json")`.
///
/// `target` is `(d,)` or a set `(m, d)` (patch sets under `chamfer`: `(m, d)`
/// or `(k, m, d)`); `positives` and `negatives` one sample per row; `holdout`
/// a fraction of each set kept for the report (whole runs of `block` rows).
#[pyfunction]
#[pyo3(signature = (target, positives, *, negatives = None, metric = "l2", alpha = 0.1, mode = "recall", family = 1, holdout = None, block = 1, seed = 1, output = None))]
#[allow(clippy::too_many_arguments)]
fn calibrate<'py>(
    py: Python<'py>,
    target: &Bound<'py, PyAny>,
    positives: &Bound<'py, PyAny>,
    negatives: Option<&Bound<'py, PyAny>>,
    metric: &str,
    alpha: f64,
    mode: &str,
    family: u32,
    holdout: Option<f64>,
    block: usize,
    seed: u64,
    output: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    use etl_calibrate::{Holdout, Mode, Request};
    let metric = etl_runtime::table::Metric::from_name(metric).ok_or_else(|| {
        let names: Vec<&str> = etl_runtime::table::Metric::ALL.iter().map(|m| m.name()).collect();
        PyValueError::new_err(format!("unknown metric `{metric}` (one of {})", names.join(", ")))
    })?;
    let mode = match mode {
        "recall" => Mode::Recall,
        "false-accept" => Mode::FalseAccept,
        other => return Err(PyValueError::new_err(format!("unknown mode `{other}` (recall or false-accept)"))),
    };
    let (shape, data) = shaped(target)?;
    let (members, cols) = etl_calibrate::target_layout(metric, &shape).map_err(PyValueError::new_err)?;
    let target = etl_calibrate::Samples::new(data.len() / members.max(1), data)
        .map_err(|e| PyValueError::new_err(format!("target: {e}")))?;
    let positives = samples("positives", positives)?;
    let negatives = negatives.map(|n| samples("negatives", n)).transpose()?;
    let request = Request {
        target: &target,
        target_members: members,
        cols,
        metric,
        alpha,
        family,
        mode,
        positives: &positives,
        negatives: negatives.as_ref(),
        holdout: holdout.map_or(Holdout::None, Holdout::Fraction),
        seed,
        block,
    };
    let c = etl_calibrate::calibrate(&request).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let json = etl_calibrate::to_json(&c);
    if let Some(path) = output {
        std::fs::write(&path, &json).map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))?;
    }
    py.import("json")?.call_method1("loads", (json,))
}

/// The shared-memory payloads' layouts, from the Rust types themselves
/// (`etl_runtime::transport`): `etl.transport` checks its ctypes mirror
/// against them at import.
#[pyfunction]
fn _transport_layout(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use etl_runtime::transport::{self, FrameHeader, VerdictRecord, flags};
    use std::mem::{align_of, offset_of, size_of};
    let layout = PyDict::new(py);
    let frame = [
        ("sequence", offset_of!(FrameHeader, sequence)),
        ("timestamp_ns", offset_of!(FrameHeader, timestamp_ns)),
        ("publisher", offset_of!(FrameHeader, publisher)),
        ("frame_len", offset_of!(FrameHeader, frame_len)),
        ("layout", offset_of!(FrameHeader, layout)),
    ];
    let verdict = [
        ("spec", offset_of!(VerdictRecord, spec)),
        ("flags", offset_of!(VerdictRecord, flags)),
        ("t", offset_of!(VerdictRecord, t)),
        ("frame", offset_of!(VerdictRecord, frame)),
        ("lo", offset_of!(VerdictRecord, lo)),
        ("hi", offset_of!(VerdictRecord, hi)),
        ("witness_frame", offset_of!(VerdictRecord, witness_frame)),
        ("witness_node", offset_of!(VerdictRecord, witness_node)),
        ("reserved", offset_of!(VerdictRecord, reserved)),
    ];
    layout.set_item(
        "FrameHeader",
        (transport::FRAME_HEADER_TYPE_NAME, size_of::<FrameHeader>(), align_of::<FrameHeader>(), frame.to_vec()),
    )?;
    layout.set_item(
        "VerdictRecord",
        (transport::VERDICT_TYPE_NAME, size_of::<VerdictRecord>(), align_of::<VerdictRecord>(), verdict.to_vec()),
    )?;
    let bits = [
        ("FINAL", flags::FINAL),
        ("EARLY", flags::EARLY),
        ("VIOLATED", flags::VIOLATED),
        ("SATISFIED", flags::SATISFIED),
        ("TRUNCATED", flags::TRUNCATED),
        ("WITNESS", flags::WITNESS),
    ];
    layout.set_item("flags", bits.to_vec())?;
    layout.set_item("no_witness_frame", VerdictRecord::NONE)?;
    layout.set_item("default_prefix", transport::DEFAULT_PREFIX)?;
    Ok(layout)
}

#[pymodule]
fn _etl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Table>()?;
    m.add_class::<Monitor>()?;
    m.add_class::<Verdict>()?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(explain, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(_transport_layout, m)?)?;
    let py = m.py();
    m.add("SpecError", py.get_type::<SpecError>())?;
    m.add("TableError", py.get_type::<TableError>())?;
    m.add("FrameError", py.get_type::<FrameError>())?;
    Ok(())
}
