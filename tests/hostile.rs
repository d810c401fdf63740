//! The hostile-input corpus: `tests/hostile/*.case`, one class of attack per
//! file (see `tests/hostile/README.md` for the format). Each case runs `etlc`
//! in-process on a thread with a small stack, in this test profile (debug
//! assertions and overflow checks on), and must end with the exit code and
//! messages it names, within its time and heap budget: no panic, no abort, no
//! stack overflow, no wrong verdict with exit 0.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A parsed `.case` file.
#[derive(Debug)]
struct Case {
    name: String,
    args: Vec<String>,
    files: Vec<(String, Vec<u8>)>,
    /// Named pipes to make in the scratch directory.
    fifos: Vec<String>,
    exit: u8,
    stdout: Vec<String>,
    stderr: Vec<String>,
    not_stderr: Vec<String>,
    not_stdout: Vec<String>,
    stderr_max: u64,
    seconds: u64,
    heap_bytes: u64,
    stack_bytes: usize,
}

/// What one run printed.
struct Outcome {
    code: u8,
    stdout: String,
    stderr: String,
    peak_heap: u64,
}

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hostile")
}

/// `{{N*text}}` repeated, `\xNN` bytes, `\n` and `\\`, elsewhere the text as is.
fn expand(line: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(open) = rest.find("{{") {
        out.extend(unescape(&rest[..open])?);
        let close = rest[open..].find("}}").ok_or_else(|| format!("unclosed `{{{{` in `{line}`"))? + open;
        let inner = &rest[open + 2..close];
        let (count, text) = inner.split_once('*').ok_or_else(|| format!("`{{{{{inner}}}}}` is not `N*text`"))?;
        let count: usize = count.trim().parse().map_err(|_| format!("bad count in `{{{{{inner}}}}}`"))?;
        let unit = unescape(text)?;
        for _ in 0..count {
            out.extend_from_slice(&unit);
        }
        rest = &rest[close + 2..];
    }
    out.extend(unescape(rest)?);
    Ok(out)
}

fn unescape(text: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'\\' && i + 1 < bytes.len() {
            match bytes[i + 1] {
                b'n' => out.push(b'\n'),
                b'r' => out.push(b'\r'),
                b'\\' => out.push(b'\\'),
                b'x' if i + 3 < bytes.len() => {
                    let hex = std::str::from_utf8(&bytes[i + 2..i + 4]).map_err(|e| e.to_string())?;
                    out.push(u8::from_str_radix(hex, 16).map_err(|_| format!("bad escape `\\x{hex}`"))?);
                    i += 2;
                }
                other => return Err(format!("unknown escape `\\{}`", other as char)),
            }
            i += 2;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

/// An `.npy` file of little-endian f32 with `shape`, as numpy writes it.
fn npy(shape: &[usize], values: &[f32]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let shape = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    npy_with_header(&format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}"), values)
}

fn npy_with_header(dict: &str, values: &[f32]) -> Vec<u8> {
    let mut header = dict.to_string();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    for v in values {
        out.extend(v.to_le_bytes());
    }
    out
}

fn parse_value(word: &str) -> Result<f32, String> {
    match word {
        "nan" => Ok(f32::NAN),
        "inf" => Ok(f32::INFINITY),
        "-inf" => Ok(f32::NEG_INFINITY),
        w => w.parse().map_err(|_| format!("bad value `{w}`")),
    }
}

fn size(text: &str) -> Result<u64, String> {
    let (n, unit) = text.split_at(text.find(|c: char| !c.is_ascii_digit()).unwrap_or(text.len()));
    let n: u64 = n.parse().map_err(|_| format!("bad size `{text}`"))?;
    match unit {
        "KiB" => Ok(n << 10),
        "MiB" => Ok(n << 20),
        "GiB" => Ok(n << 30),
        _ => Err(format!("bad size unit in `{text}` (KiB, MiB or GiB)")),
    }
}

/// A message fragment, with the escapes of [`unescape`] (`\n` for a line break).
fn fragment(text: &str) -> Result<String, String> {
    String::from_utf8(unescape(text)?).map_err(|e| e.to_string())
}

fn parse_case(name: &str, text: &str) -> Result<Case, String> {
    let mut case = Case {
        name: name.to_string(),
        args: vec![],
        files: vec![],
        fifos: vec![],
        exit: 0,
        stdout: vec![],
        stderr: vec![],
        not_stderr: vec![],
        not_stdout: vec![],
        stderr_max: 1 << 20,
        seconds: 20,
        heap_bytes: 256 << 20,
        stack_bytes: 512 << 10,
    };
    let mut exit = None;
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let (key, value) = line.split_once(':').map_or((line, ""), |(k, v)| (k, v.trim()));
        match key {
            "args" => case.args = value.split_whitespace().map(String::from).collect(),
            "exit" => exit = Some(value.parse().map_err(|_| format!("bad exit `{value}`"))?),
            "stdout" => case.stdout.push(fragment(value)?),
            "stderr" => case.stderr.push(fragment(value)?),
            "not-stderr" => case.not_stderr.push(fragment(value)?),
            "not-stdout" => case.not_stdout.push(fragment(value)?),
            "stderr-max" => case.stderr_max = size(value)?,
            "seconds" => case.seconds = value.parse().map_err(|_| format!("bad seconds `{value}`"))?,
            "heap" => case.heap_bytes = size(value)?,
            "stack" => case.stack_bytes = size(value)? as usize,
            "fifo" => case.fifos.push(value.to_string()),
            "npy" => {
                // npy: NAME (d1, d2, ...) v1 v2 ...
                let (file, rest) = value.split_once(' ').ok_or("npy: NAME (shape) values")?;
                let (shape, values) = rest.split_once(')').ok_or("npy: the shape in parentheses")?;
                let shape: Vec<usize> = shape
                    .trim_start_matches([' ', '('])
                    .split(',')
                    .filter(|s| !s.trim().is_empty())
                    .map(|s| s.trim().parse().map_err(|_| format!("bad dimension `{s}`")))
                    .collect::<Result<_, _>>()?;
                let values: Vec<f32> = values.split_whitespace().map(parse_value).collect::<Result<_, _>>()?;
                let expect: usize = shape.iter().product();
                if values.len() != expect {
                    return Err(format!("npy {file}: {} values for shape {shape:?}", values.len()));
                }
                case.files.push((file.to_string(), npy(&shape, &values)));
            }
            "npy-header" => {
                // npy-header: NAME {dict} v1 v2 ... (a crafted header over these values)
                let (file, rest) = value.split_once(' ').ok_or("npy-header: NAME {dict} values")?;
                let close = rest.rfind('}').ok_or("npy-header: the dict in braces")?;
                let values: Vec<f32> =
                    rest[close + 1..].split_whitespace().map(parse_value).collect::<Result<_, _>>()?;
                case.files.push((file.to_string(), npy_with_header(&rest[..=close], &values)));
            }
            "file" => {
                // file: NAME, then its lines up to `end` (a final newline added).
                let mut content = Vec::new();
                loop {
                    let line = lines.next().ok_or_else(|| format!("file {value}: no `end`"))?;
                    if line == "end" {
                        break;
                    }
                    content.extend(expand(line)?);
                    content.push(b'\n');
                }
                case.files.push((value.to_string(), content));
            }
            other => return Err(format!("unknown key `{other}`")),
        }
    }
    case.exit = exit.ok_or("no `exit:` line")?;
    if case.args.is_empty() {
        return Err("no `args:` line".into());
    }
    Ok(case)
}

fn run(case: &Case) -> Result<Outcome, String> {
    let dir = crate::scratch_dir("hostile", &case.name);
    for (name, content) in &case.files {
        std::fs::write(dir.join(name), content).map_err(|e| e.to_string())?;
    }
    for name in &case.fifos {
        let made = std::process::Command::new("mkfifo").arg(dir.join(name)).status().map_err(|e| e.to_string())?;
        if !made.success() {
            return Err(format!("mkfifo {name} failed"));
        }
    }
    let dir_text = dir.display().to_string();
    let args: Vec<String> = std::iter::once("etlc".to_string())
        .chain(case.args.iter().map(|a| a.replace("$dir", &dir_text).replace("$root", env!("CARGO_MANIFEST_DIR"))))
        .collect();
    let (send, receive) = mpsc::channel();
    let started = Instant::now();
    let thread = std::thread::Builder::new().name(case.name.clone()).stack_size(case.stack_bytes).spawn(move || {
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let code = etl::etlc::cli::run(args, &mut out, &mut err);
        let outcome = Outcome {
            code,
            stdout: String::from_utf8_lossy(&out).into_owned(),
            stderr: String::from_utf8_lossy(&err).into_owned(),
            peak_heap: crate::peak_heap_bytes(),
        };
        let _ = send.send(outcome);
    });
    thread.map_err(|e| e.to_string())?;
    let outcome = match receive.recv_timeout(Duration::from_secs(case.seconds)) {
        Ok(outcome) => outcome,
        Err(mpsc::RecvTimeoutError::Timeout) => return Err(format!("still running after {} s", case.seconds)),
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            return Err(format!(
                "panicked after {:.1} s (see the panic message above)",
                started.elapsed().as_secs_f64()
            ));
        }
    };
    std::fs::remove_dir_all(&dir).ok();
    Ok(outcome)
}

fn verify(case: &Case, o: &Outcome) -> Vec<String> {
    let mut problems = vec![];
    if o.code != case.exit {
        problems.push(format!("exit {} (expected {})", o.code, case.exit));
    }
    for want in &case.stdout {
        if !o.stdout.contains(want.as_str()) {
            problems.push(format!("stdout lacks `{want}`"));
        }
    }
    for want in &case.stderr {
        if !o.stderr.contains(want.as_str()) {
            problems.push(format!("stderr lacks `{want}`"));
        }
    }
    for unwanted in &case.not_stderr {
        if o.stderr.contains(unwanted.as_str()) {
            problems.push(format!("stderr has `{unwanted}`"));
        }
    }
    for unwanted in &case.not_stdout {
        if o.stdout.contains(unwanted.as_str()) {
            problems.push(format!("stdout has `{unwanted}`"));
        }
    }
    if o.stderr.len() as u64 > case.stderr_max {
        problems.push(format!("stderr holds {} bytes (at most {})", o.stderr.len(), case.stderr_max));
    }
    if o.peak_heap > case.heap_bytes {
        problems.push(format!("held {} MiB of heap (budget {} MiB)", o.peak_heap >> 20, case.heap_bytes >> 20));
    }
    if !problems.is_empty() {
        let cut = |s: &str| s.chars().take(3000).collect::<String>();
        problems.push(format!("--- stdout:\n{}\n--- stderr:\n{}", cut(&o.stdout), cut(&o.stderr)));
    }
    problems
}

#[test]
fn the_hostile_corpus_is_refused_clearly() {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(corpus())
        .expect("tests/hostile exists")
        .map(|e| e.expect("a readable directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "case"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 10, "the corpus has only {} cases", paths.len());
    let mut failures = vec![];
    for path in &paths {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(path).unwrap();
        let result = parse_case(&name, &text).and_then(|case| run(&case).map(|o| verify(&case, &o)));
        match result {
            Ok(problems) if problems.is_empty() => {}
            Ok(problems) => failures.push(format!("{name}: {}", problems.join("\n  "))),
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{} of {} cases failed:\n{}", failures.len(), paths.len(), failures.join("\n\n"));
}
