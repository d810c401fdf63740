//! Data-driven conformance cases (`tests/conformance/*.case`): a spec, its
//! targets, a trace and the expected robustness at every frame, with a
//! one-line rationale. Each case runs through the reference evaluator and —
//! unless it is offline-only — the compiled streaming monitor.
//!
//! Format: `key: value` header lines (`why`, optional `offline: true`,
//! `tolerance: 1e-6`), then sections: `--- spec` (spec text), `--- target NAME`
//! (rows of floats: one row is one embedding, several rows a set), `--- trace`
//! (a header naming the columns, then one frame per row, inputs flattened in
//! declaration order), `--- expect` (CSV: `t,spec...`, then one row per frame).

use etl::compiler::trace::Trace;
use etl::compiler::{check_source, lower, npy, reference};
use etl::runtime::MonitorTable;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

struct Case {
    why: String,
    offline: bool,
    tolerance: f32,
    spec: String,
    targets: Vec<(String, Vec<Vec<f32>>)>,
    frames: Vec<Vec<f32>>,
    expect_names: Vec<String>,
    expect: Vec<Vec<f32>>,
}

fn floats(line: &str) -> Vec<f32> {
    line.split(',').map(|c| c.trim().parse::<f32>().unwrap_or_else(|_| panic!("bad number `{c}`"))).collect()
}

fn parse_case(text: &str) -> Case {
    let mut header = BTreeMap::new();
    let mut sections: Vec<(String, Vec<&str>)> = Vec::new();
    for line in text.lines() {
        if let Some(name) = line.strip_prefix("--- ") {
            sections.push((name.trim().to_string(), Vec::new()));
        } else if let Some((_, body)) = sections.last_mut() {
            body.push(line);
        } else if let Some((k, v)) = line.split_once(':') {
            header.insert(k.trim().to_string(), v.trim().to_string());
        }
    }
    let mut case = Case {
        why: header.get("why").cloned().expect("every case says why"),
        offline: header.get("offline").is_some_and(|v| v == "true"),
        tolerance: header.get("tolerance").map_or(0.0, |v| v.parse().unwrap()),
        spec: String::new(),
        targets: vec![],
        frames: vec![],
        expect_names: vec![],
        expect: vec![],
    };
    for (name, body) in sections {
        let rows = body.iter().filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        if name == "spec" {
            case.spec = body.join("\n");
        } else if let Some(t) = name.strip_prefix("target ") {
            case.targets.push((t.trim().to_string(), rows.map(|l| floats(l)).collect()));
        } else if name == "trace" {
            case.frames = rows.skip(1).map(|l| floats(l)).collect();
        } else if name == "expect" {
            let mut rows = rows;
            let head = rows.next().expect("expect header");
            case.expect_names = head.split(',').skip(1).map(|s| s.trim().to_string()).collect();
            case.expect = rows.map(|l| floats(l)[1..].to_vec()).collect();
        } else {
            panic!("unknown section `{name}`");
        }
    }
    case
}

fn close(got: f32, want: f32, tolerance: f32) -> bool {
    got.to_bits() == want.to_bits() || (got - want).abs() <= tolerance
}

fn run_case(path: &Path) -> Result<(), String> {
    let case = parse_case(&std::fs::read_to_string(path).unwrap());
    let dir: PathBuf = std::env::temp_dir().join(format!(
        "etl-conf-{}-{}",
        std::process::id(),
        path.file_stem().unwrap().to_string_lossy()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, rows) in &case.targets {
        let shape = if rows.len() == 1 { vec![rows[0].len()] } else { vec![rows.len(), rows[0].len()] };
        npy::write_npy(&dir.join(format!("{name}.npy")), &shape, &rows.concat()).unwrap();
    }
    let program = check_source(&case.spec, &dir).map_err(|d| format!("spec does not check: {d:?}"))?;
    let frame_len = program.frame_len();
    let trace = Trace::from_frames(frame_len, case.frames.concat());
    let names: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
    if names != case.expect_names.iter().map(String::as_str).collect::<Vec<_>>() {
        return Err(format!("expect header names {:?}, specs are {names:?}", case.expect_names));
    }
    let compare = |who: &str, values: &[Vec<f32>]| -> Result<(), String> {
        for (t, row) in case.expect.iter().enumerate() {
            for (s, want) in row.iter().enumerate() {
                let got = values[s][t];
                if !close(got, *want, case.tolerance) {
                    return Err(format!("{who}: spec `{}` at t = {t}: got {got}, expected {want}", names[s]));
                }
            }
        }
        Ok(())
    };
    if case.expect.len() != trace.len() {
        return Err(format!("{} expected rows for {} frames", case.expect.len(), trace.len()));
    }
    compare("reference", &reference::evaluate_all(&program, &trace))?;
    if !case.offline {
        let words = lower::lower(&program).map_err(|d| format!("does not lower: {d:?}"))?;
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let streamed = crate::differential::run_monitor(table, &trace, &[]);
        let values: Vec<Vec<f32>> = streamed.iter().map(|s| s.iter().map(|v| v.1).collect()).collect();
        compare("runtime", &values)?;
    }
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}

#[test]
fn conformance_cases() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    paths.retain(|p| p.extension().is_some_and(|e| e == "case"));
    paths.sort();
    assert!(paths.len() >= 10, "only {} cases", paths.len());
    let failures: Vec<String> = paths
        .iter()
        .filter_map(|p| {
            let why = parse_case(&std::fs::read_to_string(p).unwrap()).why;
            run_case(p).err().map(|e| format!("{}: {e}\n  (the case: {why})", p.file_name().unwrap().to_string_lossy()))
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
