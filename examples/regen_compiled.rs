//! Rewrites the code `etlc rust` generates that the repository keeps
//! (tests/compiled/passes.rs, benches/compiled.rs, the firmware example's
//! table and pass) after a change to the compiler's output:
//!
//! ```text
//! cargo run --example regen_compiled
//! ```
//!
//! The test `compiled::generated_passes_are_up_to_date` fails until this has
//! run. It is an example, not a test, so that it builds when the files it
//! replaces no longer do.

#[path = "../tests/compiled/generate.rs"]
mod generate;

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for (path, bytes) in generate::files(root) {
        let full = root.join(path);
        if std::fs::read(&full).ok().as_deref() == Some(bytes.as_slice()) {
            println!("unchanged {path}");
        } else {
            std::fs::write(&full, &bytes).unwrap_or_else(|e| panic!("cannot write {path}: {e}"));
            println!("wrote     {path}");
        }
    }
}
