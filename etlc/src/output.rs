//! Writing a command's output file: never over one of its inputs, and
//! atomically (a temporary file beside it, renamed into place), so that an
//! interrupted or failed command leaves no half-written file and the old one
//! intact.

use std::path::{Path, PathBuf};

/// Whether `a` and `b` name the same existing file (through links too).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Refuses `output` if it is one of `inputs` (`compile c.etl -o c.etl` would
/// turn the spec into a table).
///
/// # Errors
/// A message naming the input it would overwrite.
pub fn refuse_inputs<'a>(output: &Path, inputs: impl IntoIterator<Item = &'a Path>) -> Result<(), String> {
    match inputs.into_iter().find(|input| same_file(output, input)) {
        Some(input) => Err(format!(
            "the output `{}` is the input `{}`: writing it would destroy the input (choose another -o)",
            output.display(),
            input.display()
        )),
        None => Ok(()),
    }
}

/// Writes `output` through `write`, which is given a temporary path in the
/// same directory; renamed into place only if `write` succeeds.
///
/// # Errors
/// A message for a failed write or rename (the temporary file is removed).
pub fn write_atomically(output: &Path, write: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
    let temporary = temporary_beside(output);
    let result = write(&temporary).and_then(|()| {
        std::fs::rename(&temporary, output).map_err(|e| format!("cannot write `{}`: {e}", output.display()))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// [`write_atomically`] for bytes in memory.
///
/// # Errors
/// As [`write_atomically`].
pub fn write_bytes(output: &Path, bytes: &[u8]) -> Result<(), String> {
    write_atomically(output, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| format!("cannot write `{}`: {e}", output.display()))
    })
}

/// `.<name>.etlc-<pid>.tmp` beside `output`; the extension is kept at the
/// end for writers that choose a format by it (plots: `.png`, `.svg`).
pub(crate) fn temporary_beside(output: &Path) -> PathBuf {
    let name = output.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let (stem, ext) = match name.rsplit_once('.') {
        Some((stem, ext)) if !stem.is_empty() => (stem.to_string(), format!(".{ext}")),
        _ => (name.clone(), String::new()),
    };
    output.with_file_name(format!(".{stem}.etlc-{}.tmp{ext}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = std::env::temp_dir().join(format!("etlc-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("t.etlm");
        std::fs::write(&out, b"old").unwrap();
        let e = write_atomically(&out, |tmp| {
            std::fs::write(tmp, b"half").unwrap();
            Err("interrupted".into())
        });
        assert_eq!(e, Err("interrupted".into()));
        assert_eq!(std::fs::read(&out).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "the temporary file is gone");
        write_bytes(&out, b"new").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"new");
        assert!(refuse_inputs(&out, [out.as_path()]).is_err());
        assert!(refuse_inputs(&dir.join("other"), [out.as_path()]).is_ok());
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn the_temporary_keeps_the_extension() {
        assert_eq!(temporary_beside(Path::new("d/plot.png")).extension().unwrap(), "png");
    }
}
