//! Snapshot tests of rendered diagnostics: each `tests/diagnostics/*.etl` is
//! checked (and, if it checks, lowered for streaming); the rendered output must
//! equal the `.stderr` file beside it. `ETL_BLESS=1 cargo test` rewrites them.

use etl::compiler::{analyze, diagnostic::render, lower};
use std::path::Path;

fn diagnose(path: &Path) -> String {
    let src = std::fs::read_to_string(path).unwrap();
    let dir = path.parent().unwrap();
    let name = format!("{}", path.file_name().unwrap().to_string_lossy());
    let diagnostics = match analyze(&src, dir) {
        (None, d) => d,
        (Some(program), mut d) => {
            d.extend(lower::lower(&program).err().unwrap_or_default());
            d
        }
    };
    // Paths in messages are made relative so snapshots do not depend on the checkout.
    render(&name, &src, &diagnostics).replace(&format!("{}", dir.display()), "<dir>")
}

#[test]
fn rendered_diagnostics_match_snapshots() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/diagnostics");
    let bless = std::env::var_os("ETL_BLESS").is_some();
    let mut failures = Vec::new();
    let mut n = 0;
    let mut entries: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for path in entries.into_iter().filter(|p| p.extension().is_some_and(|e| e == "etl")) {
        n += 1;
        let got = diagnose(&path);
        assert!(!got.is_empty(), "{} produced no diagnostic", path.display());
        let snapshot = path.with_extension("stderr");
        if bless {
            std::fs::write(&snapshot, &got).unwrap();
            continue;
        }
        let want = std::fs::read_to_string(&snapshot).unwrap_or_default();
        if got != want {
            failures.push(format!("--- {}\n{got}", snapshot.display()));
        }
    }
    assert!(n >= 10, "only {n} diagnostic cases");
    assert!(failures.is_empty(), "snapshots differ (ETL_BLESS=1 to accept):\n{}", failures.join("\n"));
}
