//! `etlc` end to end, in-process (the same function the binary runs).

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn example(file: &str) -> String {
    root().join("examples/reach_avoid").join(file).display().to_string()
}

/// Runs etlc; returns (status, stdout, stderr).
pub fn etlc(args: &[&str]) -> (u8, String, String) {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let all: Vec<&str> = std::iter::once("etlc").chain(args.iter().copied()).collect();
    let code = etl::etlc::cli::run(all, &mut out, &mut err);
    (code, String::from_utf8(out).unwrap(), String::from_utf8(err).unwrap())
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    crate::scratch_dir("cli", name)
}

#[test]
fn check_compile_dump_run_and_eval_the_bundled_example() {
    let spec = example("spec.etl");
    let trace = example("trace.npy");
    let (code, out, _) = etlc(&["check", &spec]);
    assert_eq!(code, 0);
    assert!(out.contains("ok, 3 specs"), "{out}");

    let dir = temp_dir("example");
    let table = dir.join("spec.etlm").display().to_string();
    let (code, out, err) = etlc(&["compile", &spec, "-o", &table]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("state:") && out.contains("spec `reach_avoid`: delay 90 frames"), "{out}");

    let (code, out, _) = etlc(&["dump", &table]);
    assert_eq!(code, 0);
    assert!(out.contains("cos(z, kitchen)") && out.contains("G[0,90]"), "{out}");

    let (code, run, err) = etlc(&["run", &table, "--trace", &trace]);
    assert_eq!(code, 0, "{err}");
    let (code, eval, _) = etlc(&["eval", &spec, "--trace", &trace]);
    assert_eq!(code, 0);
    assert_eq!(run, eval, "the streaming monitor and the reference evaluator print the same CSV");
    let lines: Vec<&str> = run.lines().collect();
    assert_eq!(lines[0], "t,reach_avoid,settle,safe_arrival");
    assert_eq!(lines.len(), 1 + 150);
    assert!(err.contains("spec `reach_avoid`: ρ(0) = -") && err.contains("(violated)"), "{err}");

    // The stove glance breaks reach_avoid: --fail-on-violation turns that into status 1.
    let (code, _, _) = etlc(&["run", &spec, "--trace", &trace, "--fail-on-violation", "--quiet"]);
    assert_eq!(code, 1);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn unbounded_future_is_for_eval_only() {
    let dir = temp_dir("unbounded");
    let spec = dir.join("s.etl");
    std::fs::write(&spec, "input u: f32\nspec reach = F (u > 0)\n").unwrap();
    let csv = dir.join("t.csv");
    std::fs::write(&csv, "u\n-0.0461393\n-0.05276561\n0.08344626\n0.0541718\n").unwrap();
    let spec = spec.display().to_string();
    let csv = csv.display().to_string();

    let (code, _, err) = etlc(&["run", &spec, "--trace", &csv]);
    assert_eq!(code, 2);
    assert!(err.contains("unbounded `F`") && err.contains("hint: bound it, e.g. `F[0, 300] φ`"), "{err}");

    let (code, out, _) = etlc(&["eval", &spec, "--trace", &csv]);
    assert_eq!(code, 0);
    assert_eq!(out, "t,reach\n0,0.08344626\n1,0.08344626\n2,0.08344626\n3,0.0541718\n");
    let (code, _, _) = etlc(&["check", &spec, "--offline"]);
    assert_eq!(code, 0);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_inputs_exit_2_with_a_message() {
    let spec = example("spec.etl");
    let (code, _, err) = etlc(&["run", &spec, "--trace", "/nonexistent/trace.npy"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot open `/nonexistent/trace.npy`"), "{err}");

    let dir = temp_dir("bad");
    let wrong = dir.join("wrong.npy");
    etl::compiler::npy::write_npy(&wrong, &[4, 7], &[0.0; 28]).unwrap();
    let (code, _, err) = etlc(&["run", &spec, "--trace", &wrong.display().to_string()]);
    assert_eq!(code, 2);
    assert!(err.contains("input `z` needs an array of shape (n, 32), found (4, 7)"), "{err}");

    let junk = dir.join("junk.etlm");
    std::fs::write(&junk, b"not a table at all, not even close: just some text that is longer than a header is")
        .unwrap();
    let (code, _, err) = etlc(&["dump", &junk.display().to_string()]);
    assert_eq!(code, 2);
    assert!(err.contains("is not a valid monitor table: not a monitor table (bad label)"), "{err}");

    let (code, _, err) = etlc(&["frobnicate"]);
    assert_eq!(code, 2);
    assert!(err.contains("unrecognized subcommand"), "{err}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn help_explains_itself() {
    let (code, out, _) = etlc(&["--help"]);
    assert_eq!(code, 0);
    for cmd in ["check", "compile", "dump", "eval", "run"] {
        assert!(out.contains(cmd), "{out}");
    }
    let (code, out, _) = etlc(&["run", "--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("--fail-on-violation") && out.contains(".npz"), "{out}");
}

#[test]
fn npz_traces_feed_several_inputs() {
    let dir = temp_dir("npz");
    let spec = dir.join("s.etl");
    std::fs::write(&spec, "input z: f32[2]\ninput speed: f32\ntarget home = \"home.npy\"\nspec ok = G[0, 1] (l1(z, home) <= 1 && speed < 2)\n").unwrap();
    etl::compiler::npy::write_npy(&dir.join("home.npy"), &[2], &[0.0, 0.0]).unwrap();
    let npz = dir.join("t.npz");
    etl::compiler::npy::write_npz(
        &npz,
        &[("speed", &[3], &[1.0, 1.5, 0.5]), ("z", &[3, 2], &[0.0, 0.5, 0.25, 0.25, 1.0, 1.0])],
    )
    .unwrap();
    let (code, out, err) = etlc(&["run", &spec.display().to_string(), "--trace", &npz.display().to_string()]);
    assert_eq!(code, 0, "{err}");
    // ρ(t) = min over [t, t+1] of min(1 - l1, 2 - speed).
    assert_eq!(out, "t,ok\n0,0.5\n1,-1\n2,-1\n");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn early_verdicts_come_before_the_window_closes() {
    let spec = example("spec.etl");
    let trace = example("trace.npy");
    let (code, early_csv, err) = etlc(&["run", &spec, "--trace", &trace, "--early", "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let (_, plain_csv, _) = etlc(&["run", &spec, "--trace", &trace, "--quiet"]);
    assert_eq!(early_csv, plain_csv, "--early leaves the CSV unchanged");
    let mut lines = err.lines();
    assert_eq!(lines.next(), Some("early verdicts (frame,spec,t,lo,hi,verdict):"));
    // The stove glance at frame 36 breaks reach_avoid for t = 0: reported then,
    // 54 frames before G[0, 3s] closes at frame 90.
    let first = lines.find(|l| l.contains(",reach_avoid,0,")).expect("an early verdict for reach_avoid at t = 0");
    let cells: Vec<&str> = first.split(',').collect();
    assert_eq!(cells[0], "36", "{first}");
    assert_eq!(cells[5], "violated");
    assert!(cells[4].parse::<f32>().unwrap() < 0.0);
}

#[test]
fn declared_constraints_are_enforced_by_run_and_eval() {
    let dir = temp_dir("constraints");
    let spec = dir.join("s.etl");
    std::fs::write(&spec, "input speed: f32 in [0, 5]\nspec slow = G[0, 2] (speed < 1)\n").unwrap();
    let csv = dir.join("t.csv");
    std::fs::write(&csv, "speed\n0.5\n7\n0.5\n").unwrap();
    let (spec, csv) = (spec.display().to_string(), csv.display().to_string());
    // Rejected, reported with the CSV line, treated as missing; run and eval alike.
    let message = "frame 1 (line 3) rejected: input `speed` = 7 is outside its declared bounds [0, 5]";
    let (code, run, err) = etlc(&["run", &spec, "--trace", &csv]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(message), "{err}");
    assert_eq!(run, "t,slow\n0,0.5\n1,\n2,0.5\n");
    let (code, eval, err) = etlc(&["eval", &spec, "--trace", &csv]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(message), "{err}");
    assert_eq!(eval, run);
    // Or fatal, on request.
    for command in ["run", "eval"] {
        let (code, _, err) = etlc(&[command, &spec, "--trace", &csv, "--fail-on-bad-frame"]);
        assert_eq!(code, 2);
        assert!(err.contains("frame 1 (line 3): input `speed` = 7 is outside its declared bounds [0, 5]"), "{err}");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_memory_report_is_what_the_monitor_takes() {
    let spec = example("spec.etl");
    let dir = temp_dir("memory");
    let table_path = dir.join("t.etlm");
    let (code, out, _) = etlc(&["compile", &spec, "-o", &table_path.display().to_string()]);
    assert_eq!(code, 0);
    let number_after = |prefix: &str| -> usize {
        let line = out.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no `{prefix}` in {out}"));
        line[prefix.len()..].split_whitespace().next().unwrap().parse().unwrap()
    };
    let (state, early) = (number_after("state: "), number_after("early verdicts: "));
    // Which specs the interval pass keeps in constant time, as the table says.
    let spec_line = |name: &str| out.lines().find(|l| l.starts_with(&format!("spec `{name}`"))).unwrap().to_string();
    assert!(spec_line("reach_avoid").ends_with("early verdicts in constant time a frame (a closed window)"), "{out}");
    assert!(
        spec_line("settle").ends_with(
            "early verdicts in constant amortized time a frame (a window over windows over values: nothing is swept)"
        ),
        "{out}"
    );
    assert!(spec_line("safe_arrival").ends_with("final after frame t+0)"), "{out}");
    let bytes = etl::compiler::AlignedBytes::new(&std::fs::read(&table_path).unwrap());
    let (table, _) = etl::runtime::MonitorTable::from_bytes(bytes.bytes()).unwrap();
    assert_eq!(state, table.state_bytes());
    assert_eq!(early, 4 * table.state_words_with_early());
    assert_eq!(
        table.closed_specs(),
        0b011,
        "reach_avoid is closed, settle a window over one; safe_arrival has no delay"
    );
    let mut words = vec![0u32; state / 4];
    assert!(etl::runtime::Monitor::new(table, &mut words).is_ok(), "exactly the reported size works");
    assert!(etl::runtime::Monitor::new(table, &mut words[1..]).is_err(), "one word less is refused");
    let mut words = vec![0u32; early / 4];
    assert!(etl::runtime::Monitor::with_early_verdicts(table, &mut words).is_ok());
    // `etlc dump` lists each node's bytes; with the value slots they add up to the state.
    let (_, dump, _) = etlc(&["dump", &table_path.display().to_string()]);
    let per_node: usize = dump
        .lines()
        .skip_while(|l| !l.starts_with("nodes"))
        .skip(2)
        .take_while(|l| l.trim_start().starts_with('n'))
        .map(|l| l.split_whitespace().last().unwrap().parse::<usize>().unwrap())
        .sum();
    assert_eq!(per_node, state, "{dump}");
    std::fs::remove_dir_all(dir).ok();
}

/// An `.npz` trace may carry arrays no input reads, of any dtype: they are
/// neither decompressed nor refused.
#[test]
fn npz_arrays_no_input_reads_are_ignored() {
    let dir = temp_dir("npz-extra");
    let spec = dir.join("s.etl");
    std::fs::write(&spec, "input x: f32\nspec up = G[0, 1] (x > 0)\n").unwrap();
    let trace = dir.join("t.npz");
    // `x`, and an int64 array beside it, as numpy's savez would write them.
    {
        use etl::compiler::npy::WriterBuilder;
        let file = std::fs::File::create(&trace).unwrap();
        let mut npz = etl::compiler::npy::NpzWriter::new(file);
        let mut w = npz.array::<f32>("x", Default::default()).unwrap().default_dtype().shape(&[3]).begin_nd().unwrap();
        w.extend([1.0f32, 2.0, 3.0]).unwrap();
        w.finish().unwrap();
        let mut w =
            npz.array::<i64>("frame_ids", Default::default()).unwrap().default_dtype().shape(&[3]).begin_nd().unwrap();
        w.extend([7i64, 8, 9]).unwrap();
        w.finish().unwrap();
    }
    let (spec, trace) = (spec.display().to_string(), trace.display().to_string());
    let (code, out, err) = etlc(&["run", &spec, "--trace", &trace, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "t,up\n0,1\n1,2\n2,3\n");
    let (code, eval, err) = etlc(&["eval", &spec, "--trace", &trace, "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(eval, out);
    std::fs::remove_dir_all(dir).ok();
}

/// `etlc calibrate` writes ε; a spec takes it with `calibrated("file")`, and
/// the predicate then compares against exactly that ε (run == eval).
#[test]
fn a_calibrated_threshold_is_the_files_epsilon() {
    let dir = temp_dir("calibrated");
    let rows: Vec<f32> = (0..40).flat_map(|k| [1.0, k as f32 / 40.0]).collect();
    etl::compiler::npy::write_npy(&dir.join("goal.npy"), &[2], &[1.0, 0.0]).unwrap();
    etl::compiler::npy::write_npy(&dir.join("pos.npy"), &[40, 2], &rows).unwrap();
    let file = |name: &str| dir.join(name).display().to_string();
    let (code, out, err) = etlc(&[
        "calibrate",
        "--target",
        &file("goal.npy"),
        "--positives",
        &file("pos.npy"),
        "--alpha",
        "0.1",
        "-o",
        &file("goal.json"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("| predicate | `l2(z, target) <= "), "{out}");
    let c = etl_calibrate_file(&file("goal.json"));
    // n = 40: the ⌈41 · 0.9⌉ = 37th smallest distance, 36/40.
    assert_eq!(c, 36.0 / 40.0);
    std::fs::write(
        dir.join("s.etl"),
        "input z: f32[2]\ntarget goal = \"goal.npy\"\nspec near = G[0, 1] (dist(z, goal) <= calibrated(\"goal.json\"))\n",
    )
    .unwrap();
    etl::compiler::npy::write_npy(&dir.join("t.npy"), &[3, 2], &[1.0, 0.5, 1.0, 0.0, 1.0, 2.0]).unwrap();
    let (code, run, err) = etlc(&["run", &file("s.etl"), "--trace", &file("t.npy"), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let (_, eval, _) = etlc(&["eval", &file("s.etl"), "--trace", &file("t.npy"), "--quiet"]);
    assert_eq!(run, eval);
    let rho0: f32 = run.lines().nth(1).unwrap().split(',').nth(1).unwrap().parse().unwrap();
    assert_eq!(rho0, 36.0f32 / 40.0 - 0.5, "ρ(0) = ε − max distance over frames 0, 1");
    // The table records the file's hash, and `dump` prints it.
    let sha: String = etl::calibrate::file_sha256(&std::fs::read(file("goal.json")).unwrap())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let (code, dump, err) = etlc(&["dump", &file("s.etl")]);
    assert_eq!(code, 0, "{err}");
    let line = dump.lines().find(|l| l.contains(&sha)).unwrap_or_else(|| panic!("no {sha} in\n{dump}"));
    assert!(line.contains("recall, α = 0.1") && line.contains("0.9 - n"), "{line}");
    std::fs::remove_dir_all(dir).ok();
}

/// `--family K` calibrates each predicate at α/K; a spec file may use K such
/// calibrations, not more (the union bound would not cover them).
#[test]
fn a_family_of_calibrations_holds_at_most_k_predicates() {
    let dir = temp_dir("family");
    let rows: Vec<f32> = (0..80).flat_map(|k| [1.0, k as f32 / 80.0]).collect();
    etl::compiler::npy::write_npy(&dir.join("goal.npy"), &[2], &[1.0, 0.0]).unwrap();
    etl::compiler::npy::write_npy(&dir.join("pos.npy"), &[80, 2], &rows).unwrap();
    let file = |name: &str| dir.join(name).display().to_string();
    for (name, alpha) in [("a", "0.1"), ("b", "0.2"), ("c", "0.3")] {
        let out = file(&format!("{name}.json"));
        let (code, table, err) = etlc(&[
            "calibrate",
            "--target",
            &file("goal.npy"),
            "--positives",
            &file("pos.npy"),
            "--alpha",
            alpha,
            "--family",
            "2",
            "-o",
            &out,
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(table.contains("over a family of 2"), "{table}");
    }
    // α = 0.1 over 2: each at 0.05, the ⌈81 · 0.95⌉ = 77th smallest of 0/80 … 79/80.
    assert_eq!(etl_calibrate_file(&file("a.json")), 76.0 / 80.0);
    let spec = |files: &[&str]| {
        let preds: Vec<String> = files.iter().map(|f| format!("dist(z, goal) <= calibrated(\"{f}.json\")")).collect();
        std::fs::write(
            dir.join("s.etl"),
            format!("input z: f32[2]\ntarget goal = \"goal.npy\"\nspec near = G[0, 1] ({})\n", preds.join(" && ")),
        )
        .unwrap();
        etlc(&["check", &file("s.etl")])
    };
    let (code, _, err) = spec(&["a", "b"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = spec(&["a", "b", "c"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("3 calibrations were made for a family of 2"), "{err}");
    assert!(err.contains("calibrate them again with `--family 3`"), "{err}");
    std::fs::remove_dir_all(dir).ok();
}

fn etl_calibrate_file(path: &str) -> f32 {
    let text = std::fs::read_to_string(path).unwrap();
    let key = "\"epsilon\": ";
    let at = text.find(key).unwrap() + key.len();
    text[at..].split([',', '\n']).next().unwrap().trim().parse().unwrap()
}

/// `etlc explain`: the chain as text, one JSON object per spec with
/// `--json`, and located errors for a spec or a time that is not there.
#[test]
fn explain_prints_the_chain_and_its_json() {
    let spec = example("../bikes/visit.etl");
    let trace = example("../bikes/trace.npy");
    let (code, text, err) = etlc(&["explain", &spec, "--trace", &trace, "--spec", "taxi_soon"]);
    assert_eq!(code, 0, "{err}");
    assert!(text.starts_with("`taxi_soon` violated at t = 0 (ρ = -0.11"), "{text}");
    assert!(text.contains("F[0, 50] (0–2 s): the greatest value over frames 0..=50 is at frame"), "{text}");
    assert!(text.contains("witness: at_taxi at frame"), "{text}");
    let (code, json, err) = etlc(&["explain", &spec, "--trace", &trace, "--json", "--t", "3"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = json.lines().collect();
    assert_eq!(lines.len(), 5, "one object per spec: {json}");
    for line in &lines {
        for key in ["\"spec\":", "\"t\":3", "\"rho\":", "\"verdict\":", "\"path\":[", "\"witness\":{"] {
            assert!(line.contains(key), "{key} missing in {line}");
        }
    }
    let (code, _, err) = etlc(&["explain", &spec, "--trace", &trace, "--spec", "nope"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("there is no spec `nope`") && err.contains("taxi_soon"), "{err}");
    let (code, _, err) = etlc(&["explain", &spec, "--trace", &trace, "--t", "250"]);
    assert_ne!(code, 0);
    assert!(err.contains("t = 250 is past the trace's last frame (249)"), "{err}");
}

/// `etlc run --explain`: one line per violation, naming the comparison and
/// frame the streaming monitor's witness gives — the frame `etlc explain`
/// (the reference) ends at; the CSV is unchanged.
#[test]
fn run_explain_names_the_frame_explain_ends_at() {
    let spec = example("../bikes/visit.etl");
    let trace = example("../bikes/trace.npy");
    let (code, csv, err) = etlc(&["run", &spec, "--trace", &trace, "--explain", "--quiet"]);
    assert_eq!(code, 0, "{err}");
    let (_, plain, _) = etlc(&["run", &spec, "--trace", &trace, "--quiet"]);
    assert_eq!(csv, plain, "--explain changes only stderr");
    for name in ["no_pedestrian", "taxi_soon"] {
        let (_, json, _) = etlc(&["explain", &spec, "--trace", &trace, "--spec", name, "--json"]);
        let key = "\"frame\":";
        let at = json.find(key).unwrap() + key.len();
        let frame: usize = json[at..].split([',', '}']).next().unwrap().parse().unwrap();
        let line = err
            .lines()
            .find(|l| l.starts_with(&format!("explain: `{name}` violated at t = 0 ")))
            .unwrap_or_else(|| panic!("no line for {name}:\n{err}"));
        assert!(line.ends_with(&format!(" at frame {frame}")), "{line} (etlc explain: frame {frame})");
    }
    assert!(
        err.contains("explain: `no_pedestrian` violated at t = 0 (ρ = -0.2096")
            && err.contains("decided by `cos(z, man_in_suit) >= 0.25`"),
        "{err}"
    );
    // Early verdicts name what decided them: the stove glance at frame 36.
    let (code, _, err) =
        etlc(&["run", &example("spec.etl"), "--trace", &example("trace.npy"), "--early", "--explain", "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("early verdicts (frame,spec,t,lo,hi,verdict,witness_frame,witness):"), "{err}");
    let first = err.lines().find(|l| l.starts_with("36,reach_avoid,0,")).unwrap_or_else(|| panic!("{err}"));
    assert!(first.ends_with(",violated,36,\"cos(z, fire) >= 0.6\""), "{first}");
}
