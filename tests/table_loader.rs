//! `MonitorTable::from_bytes` never panics and rejects what it must; committed
//! tables stay loadable (compatibility fixtures); saved fuzz inputs replay.

use etl::compiler::compile_source;
use etl::runtime::{MonitorTable, TableError};
use proptest::prelude::*;
use std::path::Path;

const SPEC: &str = "input p: f32\ninput q: f32\n\
    spec a = G[0, 5] (p < 1) && F[2, 4] (q >= 0)\n\
    spec b = (p > 0) U[1, 3] (q > 0) || O[2, 6] (p <= 0.5)\n\
    spec c = (p > 0) S (q < 0.5) -> H (q > -1)";

fn table_words() -> Vec<u32> {
    compile_source(SPEC, ".".as_ref()).expect("spec compiles")
}

use etl::fuzz::table as exercise;

#[test]
fn every_truncation_is_an_error() {
    let words = table_words();
    let bytes: &[u8] = bytemuck::cast_slice(&words);
    for len in 0..bytes.len() {
        assert!(exercise(&bytes[..len]).is_err(), "truncated to {len} bytes yet valid");
    }
    assert!(exercise(bytes).is_ok());
}

#[test]
fn misaligned_label_version_and_endianness_are_reported() {
    let words = table_words();
    let bytes: &[u8] = bytemuck::cast_slice(&words);
    let mut shifted = vec![0u8; bytes.len() + 1];
    shifted[1..].copy_from_slice(bytes);
    assert_eq!(MonitorTable::from_bytes(&shifted[1..]).unwrap_err(), TableError::Misaligned);

    let mut w = words.clone();
    w[0] ^= 1;
    assert_eq!(exercise(bytemuck::cast_slice(&w)).unwrap_err(), TableError::BadLabel);
    let mut w = words.clone();
    w[2] = w[2].swap_bytes();
    assert_eq!(exercise(bytemuck::cast_slice(&w)).unwrap_err(), TableError::BadEndianness);
    let mut w = words.clone();
    w[3] += 1;
    assert!(matches!(exercise(bytemuck::cast_slice(&w)), Err(TableError::UnsupportedVersion { .. })));
}

#[test]
fn a_table_followed_by_other_data_reports_its_own_length() {
    let mut words = table_words();
    let len = words.len() * 4;
    words.extend([7, 7, 7]);
    let (_, used) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    assert_eq!(used, len);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Any word changed to any value: an error or a table that steps without panicking.
    #[test]
    fn mutated_tables_never_panic(edits in proptest::collection::vec((any::<usize>(), any::<u32>()), 1..4)) {
        let mut words = table_words();
        for (at, value) in edits {
            let i = at % words.len();
            words[i] = value;
        }
        let _ = exercise(bytemuck::cast_slice(&words));
    }

    /// Small edits (±1, bit flips) hit the checks that random values rarely reach.
    #[test]
    fn nudged_tables_never_panic(at in any::<usize>(), bit in 0u32..32, plus in any::<bool>()) {
        let mut words = table_words();
        let i = at % words.len();
        words[i] = if plus { words[i].wrapping_add(1) } else { words[i] ^ (1 << bit) };
        let _ = exercise(bytemuck::cast_slice(&words));
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = exercise(&bytes);
    }
}

/// Inputs saved from fuzzing (`fuzz/`) and from bugs: each must load or fail
/// without panicking, and parse or fail without panicking.
#[test]
fn saved_fuzz_inputs_replay() {
    fn table(bytes: &[u8]) {
        let _ = exercise(bytes);
    }
    fn grammar(bytes: &[u8]) {
        etl::fuzz::spec_in(etl::fuzz::grammar_spec(bytes).as_bytes(), etl::fuzz::FIXTURES.as_ref());
    }
    type Target = fn(&[u8]);
    let folders = [
        ("table", table as Target),
        ("spec", etl::fuzz::spec),
        ("spec_grammar", grammar),
        ("mcap", etl::fuzz::mcap_trace),
    ];
    for (folder, run) in folders {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-inputs").join(folder);
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).expect("fuzz input folder") {
            run(&std::fs::read(entry.unwrap().path()).unwrap());
            n += 1;
        }
        assert!(n > 0, "no saved inputs in {}", dir.display());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Specs from the grammar — deep, wide, with lets, targets of every
    /// shape, odd windows and names — never panic parsing, checking,
    /// lowering or running, on a 512 KiB thread in this (debug) profile.
    #[test]
    fn grammar_specs_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let src = etl::fuzz::grammar_spec(&bytes);
        std::thread::Builder::new()
            .stack_size(512 << 10)
            .spawn(move || etl::fuzz::spec_in(src.as_bytes(), etl::fuzz::FIXTURES.as_ref()))
            .unwrap()
            .join()
            .expect("no panic");
    }
}

proptest! {
    /// Arbitrary text never panics the parser, checker or lowering.
    #[test]
    fn arbitrary_specs_never_panic(src in "(input|spec|let|target|F|G|U|S|O|H|\\[|\\]|[0-9]|,|\\(|\\)|<=|>|&&|\\|\\||->|!|=|:|f32|z|p|dist|l2|cos|chamfer| |\\n|s|ms|rate|Hz|\\.|-){0,60}") {
        etl::fuzz::spec(src.as_bytes());
    }
}

/// Tables committed by earlier builds load, equal what the compiler writes
/// today, and run. A format change must bump the version and regenerate them.
#[test]
fn compatibility_fixtures_still_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("fixtures folder") {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "etlm") {
            continue;
        }
        let spec = path.with_extension("etl");
        let src = std::fs::read_to_string(&spec).unwrap();
        let fresh = compile_source(&src, &dir).unwrap();
        let committed = std::fs::read(&path).unwrap();
        assert_eq!(
            bytemuck::cast_slice::<u32, u8>(&fresh),
            &committed[..],
            "{} differs from a fresh compile",
            path.display()
        );
        exercise(&committed).unwrap();
        n += 1;
    }
    assert!(n >= 2, "the scalar and the embeddings fixtures");
}

/// The embeddings fixture's golden bytes cover what the scalar one has not:
/// the target and norm sections, sets of embeddings and of patch sets, every metric.
#[test]
fn the_embeddings_fixture_covers_targets_sets_patches_and_every_metric() {
    use etl::runtime::table::{Metric, NodeId, Op};
    let bytes = etl::compiler::AlignedBytes::new(
        &std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/embeddings.etlm")).unwrap(),
    );
    let (table, _) = etl::runtime::MonitorTable::from_bytes(bytes.bytes()).unwrap();
    let shapes: Vec<(u32, u32)> = table.targets().map(|t| (t.embeddings.members, t.embeddings.rows)).collect();
    assert_eq!(shapes, [(1, 1), (3, 1), (1, 2), (2, 2)], "one vector, a set, one patch set, a set of patch sets");
    let metrics: Vec<Metric> = (0..table.node_count())
        .filter_map(|i| match table.node(NodeId(i as u32)) {
            Op::Dist { metric, .. } => Some(metric),
            _ => None,
        })
        .collect();
    for m in Metric::ALL {
        assert!(metrics.contains(&m), "no {} distance in the fixture", m.name());
    }
    assert!(table.inputs().any(|i| i.normalized) && table.has_declarations());
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)).unwrap()
}

/// The checksum catches what the structural checks cannot: every single bit
/// of a table with targets, flipped, and the table no longer loads — a
/// threshold, a target value, a norm or a spec's root cannot change silently.
#[test]
fn every_single_bit_flip_is_rejected() {
    let bytes = fixture("embeddings.etlm");
    let mut by_checksum = 0;
    for bit in 0..bytes.len() * 8 {
        let mut flipped = bytes.clone();
        flipped[bit / 8] ^= 1 << (bit % 8);
        let aligned = etl::compiler::AlignedBytes::new(&flipped);
        match MonitorTable::from_bytes(aligned.bytes()) {
            Ok(_) => panic!("bit {bit} (word {}) flipped, and the table still loads", bit / 32),
            Err(TableError::BadChecksum { .. }) => by_checksum += 1,
            // The label, byte order, version and section sizes are read before the checksum.
            Err(_) => {
                assert!(bit / 32 < etl::runtime::table::HEADER_WORDS, "bit {bit}: rejected, but not by the checksum")
            }
        }
    }
    assert!(
        by_checksum > bytes.len() * 8 - 16 * 32,
        "{by_checksum} of {} flips caught by the checksum",
        bytes.len() * 8
    );
}

/// A table of an earlier format says so, and what to do.
#[test]
fn an_old_table_is_reported_as_old() {
    let supported = etl::runtime::table::VERSION;
    for found in [3, 4, 5] {
        let aligned = etl::compiler::AlignedBytes::new(&fixture(&format!("old/scalar-v{found}.etlm")));
        let e = MonitorTable::from_bytes(aligned.bytes()).unwrap_err();
        assert_eq!(e, TableError::UnsupportedVersion { found, supported });
        assert!(
            e.to_string().contains(&format!("older than this build's ({supported}): compile the spec again")),
            "{e}"
        );
    }
}

/// The embeddings fixture's `at_kitchen` threshold is `calibrated(...)`: the
/// table names its comparison node and the file's SHA-256.
#[test]
fn the_calibration_record_names_the_node_and_the_file() {
    use etl::runtime::table::{CalibrationMode, Op};
    let bytes = etl::compiler::AlignedBytes::new(&fixture("embeddings.etlm"));
    let (table, _) = MonitorTable::from_bytes(bytes.bytes()).unwrap();
    let records: Vec<_> = table.calibrations().collect();
    assert_eq!(records.len(), 1, "{records:?}");
    let c = records[0];
    let json = fixture("at_kitchen.json");
    assert_eq!(c.file_sha256, etl::calibrate::file_sha256(&json));
    assert_eq!((c.mode, c.alpha, c.family), (CalibrationMode::Recall, 0.1, 1));
    let epsilon = etl::calibrate::from_json(std::str::from_utf8(&json).unwrap()).unwrap().epsilon;
    assert!(matches!(table.node(c.node), Op::Cmp { threshold, .. } if threshold == epsilon));
}

/// A calibration record on a node that is not a comparison, or out of node
/// order, or with α outside (0, 1): refused, even resealed.
#[test]
fn crafted_calibration_records_are_refused() {
    use etl::runtime::table::CALIBRATION_WORDS;
    let words =
        bytemuck::cast_slice::<u8, u32>(etl::compiler::AlignedBytes::new(&fixture("embeddings.etlm")).bytes()).to_vec();
    let record = words.len() - CALIBRATION_WORDS;
    let cases: [(usize, u32, &str); 4] = [
        (0, 0, "node is not a comparison"),
        (0, 10_000, "node out of range"),
        (2, 1.5f32.to_bits(), "α outside (0, 1)"),
        (3, 0, "a family of 0"),
    ];
    for (word, value, why) in cases {
        let mut crafted = words.clone();
        crafted[record + word] = value;
        etl::runtime::table::seal(&mut crafted);
        let e = MonitorTable::from_bytes(bytemuck::cast_slice(&crafted)).unwrap_err();
        assert!(e.to_string().contains(why), "word {word} = {value}: {e}");
    }
}

/// Names are identifiers, checked at load, so nothing printed from a table
/// (CSV header, dump, generated Rust) can be more than a name — even if the
/// checksum was recomputed by whoever crafted it.
#[test]
fn names_that_are_not_identifiers_are_refused() {
    let words = table_words();
    let name = words.iter().position(|&w| w == u32::from_le_bytes(*b"a\0\0\0")).expect("spec `a`'s name");
    for bad in [*b"a,b\0", *b"\n}\0\0", *b"1abc", *b"a b\0"] {
        let mut crafted = words.clone();
        let len = bad.iter().position(|&b| b == 0).unwrap_or(4) as u32;
        crafted[name - 1] = len;
        crafted[name] = u32::from_le_bytes(bad);
        etl::runtime::table::seal(&mut crafted);
        let e = MonitorTable::from_bytes(bytemuck::cast_slice(&crafted)).unwrap_err();
        assert!(e.to_string().contains("name is not an identifier"), "{bad:?}: {e}");
    }
}

/// A ring capacity raised in a crafted (and resealed) table: refused, not an
/// early state of hundreds of megabytes that no window of the table explains.
#[test]
fn a_ring_longer_than_any_window_needs_is_refused() {
    use etl::runtime::table::{HEADER_WORDS, NODE_WORDS};
    let words = table_words();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let nodes = HEADER_WORDS + table.input_count() * etl::runtime::table::INPUT_WORDS;
    let last = nodes + (table.node_count() - 1) * NODE_WORDS;
    let mut crafted = words.clone();
    crafted[last + 7] = 65_000_000; // interval-ring capacity (FORMAT.md, node word 7)
    etl::runtime::table::seal(&mut crafted);
    let e = MonitorTable::from_bytes(bytemuck::cast_slice(&crafted)).unwrap_err();
    assert!(e.to_string().contains("interval ring longer than any window of the table needs"), "{e}");
}

/// A constant that is NaN or `−0.0` (robustness values are neither; a
/// compiled table's constants are `±inf`): refused, even resealed.
#[test]
fn a_nan_or_negative_zero_constant_is_refused() {
    use etl::runtime::table::{HEADER_WORDS, NODE_WORDS};
    let src = "input x: f32\nspec c = G[0,2]((x > 0) U[0,3] true)\n";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let nodes = HEADER_WORDS + table.input_count() * etl::runtime::table::INPUT_WORDS;
    let node = (0..table.node_count())
        .find(|&i| matches!(table.node(etl::runtime::table::NodeId(i as u32)), etl::runtime::table::Op::Const { .. }))
        .expect("the constant `true`");
    let word = nodes + node * NODE_WORDS + 1; // the constant's bits (FORMAT.md, node word 1)
    assert_eq!(words[word], f32::INFINITY.to_bits());
    for (bits, why) in [(f32::NAN.to_bits(), "NaN constant"), ((-0.0f32).to_bits(), "negative-zero constant")] {
        let mut crafted = words.clone();
        crafted[word] = bits;
        etl::runtime::table::seal(&mut crafted);
        let e = MonitorTable::from_bytes(bytemuck::cast_slice(&crafted)).unwrap_err();
        assert!(e.to_string().contains(why), "{bits:#x}: {e}");
    }
}
