//! numpy `.npy` / `.npz` files of `f16`, `f32` or `f64`, read into `f32` in C order.

use npyz::{DType, NpyFile, Order, TypeChar};
use std::fs;
use std::io::{self, Read};

use std::path::Path;

/// npyz's `.npz` writer and the trait its array builders need, for tools and
/// tests that write arrays of other dtypes than [`write_npz`] does.
pub use npyz::{WriterBuilder, npz::NpzWriter};

/// A dense array in C (row-major) order.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    /// The dimensions, outermost first.
    pub shape: Vec<usize>,
    /// `shape.iter().product()` values.
    pub data: Vec<f32>,
}

impl Array {
    /// The shape as numpy prints it: `(250, 1280)`.
    pub fn shape_text(&self) -> String {
        shape_text(&self.shape)
    }
}

/// A shape as numpy prints it.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// Reads one `.npy` array of `f32` or `f64`.
///
/// # Errors
/// A message for an I/O failure, a malformed header, or another dtype (with a
/// hint to convert).
pub fn read_npy<R: Read>(reader: R) -> Result<Array, String> {
    read_npy_file(open(reader, None)?)
}

/// A stream whose header bytes were read ahead and are given back first.
type Replayed<R> = io::Chain<io::Cursor<Vec<u8>>, R>;

/// The most bytes a `.npy` header may take (numpy writes under 100).
const MAX_HEADER_BYTES: usize = 1 << 16;

/// Opens an `.npy` stream for npyz, after checking its header ourselves: npyz
/// multiplies the shape's dimensions unchecked (a crafted shape panics on
/// overflow) and reserves room for all of them at once (a crafted shape of
/// 10¹² floats asks for terabytes). With the stream's length in bytes
/// (`file_len`, for a file), a shape larger than the data is refused here.
fn open<R: Read>(mut reader: R, file_len: Option<u64>) -> Result<NpyFile<Replayed<R>>, String> {
    let bad = |why: &str| format!("not a valid .npy file: {why}");
    let mut prefix = vec![0u8; 10];
    reader.read_exact(&mut prefix).map_err(|_| bad("too short for a header"))?;
    if &prefix[..6] != b"\x93NUMPY" {
        return Err(bad("no numpy magic number (is it a .npy file?)"));
    }
    let header_len = match prefix[6] {
        1 => u16::from_le_bytes([prefix[8], prefix[9]]) as usize,
        2 | 3 => {
            let mut more = [0u8; 2];
            reader.read_exact(&mut more).map_err(|_| bad("truncated header"))?;
            prefix.extend(more);
            u32::from_le_bytes([prefix[8], prefix[9], more[0], more[1]]) as usize
        }
        v => return Err(bad(&format!("format version {v}.{} is unknown", prefix[7]))),
    };
    if header_len > MAX_HEADER_BYTES {
        return Err(bad(&format!("a header of {header_len} bytes")));
    }
    let start = prefix.len();
    prefix.resize(start + header_len, 0);
    reader.read_exact(&mut prefix[start..]).map_err(|_| bad("truncated header"))?;
    let text = String::from_utf8_lossy(&prefix[start..]);
    let shape = header_shape(&text).ok_or_else(|| bad("no readable `shape` in the header"))?;
    // Elements × 8 bytes (the widest dtype read) must fit in memory sizes.
    let elements = shape.iter().try_fold(1u64, |n, &d| n.checked_mul(d));
    if elements.and_then(|n| n.checked_mul(8)).is_none_or(|bytes| bytes > isize::MAX as u64) {
        return Err(format!("the array's shape {} holds more values than memory can", shape_text_u64(&shape)));
    }
    let header_len = prefix.len() as u64;
    let npy = NpyFile::new(io::Cursor::new(prefix).chain(reader)).map_err(|e| format!("not a valid .npy file: {e}"))?;
    if let (Some(file_len), Some(n), Some(width)) = (file_len, elements, npy.dtype().num_bytes()) {
        let data = file_len.saturating_sub(header_len);
        if n.saturating_mul(width as u64) > data {
            return Err(format!(
                "the header's shape {} is {n} values of {width} bytes, but the file holds {data} bytes of data",
                shape_text_u64(&shape)
            ));
        }
    }
    Ok(npy)
}

/// Opens `path` for [`open`], with its length.
fn open_file(path: &Path) -> Result<NpyFile<Replayed<io::BufReader<fs::File>>>, String> {
    let file = fs::File::open(path).map_err(|e| format!("cannot open `{}`: {e}", path.display()))?;
    let len = file.metadata().ok().filter(fs::Metadata::is_file).map(|m| m.len());
    open(io::BufReader::new(file), len)
}

/// The `shape` tuple of an `.npy` header dict (`{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }`).
fn header_shape(header: &str) -> Option<Vec<u64>> {
    let key = header.find("'shape'").or_else(|| header.find("\"shape\""))?;
    let rest = header[key + 7..].trim_start().strip_prefix(':')?.trim_start().strip_prefix('(')?;
    let inside = &rest[..rest.find(')')?];
    inside.split(',').map(str::trim).filter(|d| !d.is_empty()).map(|d| d.parse().ok()).collect()
}

fn shape_text_u64(shape: &[u64]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// Every value of `npy` as `T`, read as the file goes: the vector grows with
/// the data actually there, never ahead of it (see [`open`]).
fn values<T: npyz::Deserialize, R: Read>(npy: NpyFile<R>) -> io::Result<Vec<T>> {
    let reader = npy.data::<T>().map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
    let mut out = Vec::new();
    for v in reader {
        out.push(v?);
    }
    Ok(out)
}

fn read_npy_file<R: Read>(npy: NpyFile<R>) -> Result<Array, String> {
    let shape: Vec<usize> = npy.shape().iter().map(|&d| d as usize).collect();
    let order = npy.order();
    let width = float_width(&npy)?;
    let bad = |e: io::Error| format!("cannot read the array data: {e}");
    let data: Vec<f32> = match width {
        2 => values::<half::f16, _>(npy).map_err(bad)?.into_iter().map(f32::from).collect(),
        8 => values::<f64, _>(npy).map_err(bad)?.into_iter().map(|v| v as f32).collect(),
        _ => values::<f32, _>(npy).map_err(bad)?,
    };
    let data = match order {
        Order::C => data,
        Order::Fortran => fortran_to_c(&shape, &data),
    };
    Ok(Array { shape, data })
}

/// Reorders Fortran-order (first index fastest) data into C order.
fn fortran_to_c(shape: &[usize], data: &[f32]) -> Vec<f32> {
    let n = data.len();
    let mut out = vec![0.0; n];
    let mut index = vec![0usize; shape.len()];
    for (c_pos, slot) in out.iter_mut().enumerate() {
        // Decompose c_pos into an index (last fastest), then compose the Fortran position.
        let mut rest = c_pos;
        for (i, &d) in shape.iter().enumerate().rev() {
            index[i] = rest % d.max(1);
            rest /= d.max(1);
        }
        let mut f_pos = 0;
        let mut stride = 1;
        for (i, &d) in shape.iter().enumerate() {
            f_pos += index[i] * stride;
            stride *= d;
        }
        *slot = data[f_pos];
    }
    out
}

/// Bytes read at a time from a streamed `.npy` file.
const BLOCK: usize = 1 << 16;

/// An `.npy` file's shape, and its values read as they are needed (C order
/// only: a Fortran-order file is read whole by [`load_npy`]).
pub struct NpyStream {
    /// The dimensions, outermost first.
    pub shape: Vec<usize>,
    values: Values,
}

enum Values {
    /// Little-endian `f32` (numpy's default): bytes read in blocks of
    /// [`BLOCK`], `buf[at..end]` not yet decoded.
    F32Le { reader: Replayed<io::BufReader<fs::File>>, buf: Vec<u8>, at: usize, end: usize },
    /// Any other float dtype, value by value through npyz.
    Other(Box<dyn Iterator<Item = io::Result<f32>>>),
}

impl NpyStream {
    /// Fills `out` with the next `out.len()` values.
    ///
    /// # Errors
    /// A message if the data ends early or cannot be read.
    pub fn read(&mut self, out: &mut [f32]) -> Result<(), String> {
        let values = match &mut self.values {
            Values::F32Le { reader, buf, at, end } => {
                let mut filled = 0;
                while filled < out.len() {
                    if *end - *at < 4 {
                        // Keep the partial value, refill behind it.
                        buf.copy_within(*at..*end, 0);
                        (*end, *at) = (*end - *at, 0);
                        let n = loop {
                            match reader.read(&mut buf[*end..]) {
                                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                                other => break other.map_err(|e| format!("cannot read the array data: {e}"))?,
                            }
                        };
                        if n == 0 {
                            return Err("the array data ends before its shape says".into());
                        }
                        *end += n;
                        continue;
                    }
                    let take = ((*end - *at) / 4).min(out.len() - filled);
                    let bytes = &buf[*at..*at + 4 * take];
                    for (slot, b) in out[filled..filled + take].iter_mut().zip(bytes.chunks_exact(4)) {
                        *slot = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                    }
                    filled += take;
                    *at += 4 * take;
                }
                return Ok(());
            }
            Values::Other(values) => values,
        };
        for slot in out {
            *slot = match values.next() {
                Some(Ok(v)) => v,
                Some(Err(e)) if e.kind() != io::ErrorKind::UnexpectedEof => {
                    return Err(format!("cannot read the array data: {e}"));
                }
                Some(Err(_)) | None => return Err("the array data ends before its shape says".into()),
            };
        }
        Ok(())
    }
}

/// Opens a `.npy` file to read its values in order without holding them:
/// `Ok(None)` for a Fortran-order array of more than one dimension, whose
/// frames are not contiguous (read it with [`load_npy`]).
///
/// # Errors
/// A message naming what failed (missing file, bad format, dtype).
pub fn stream_npy(path: &Path) -> Result<Option<NpyStream>, String> {
    // Buffered for npyz's value-by-value reads; the blocks of `Values::F32Le`
    // are larger than the buffer, so BufReader passes them straight through.
    let npy = open_file(path)?;
    let shape: Vec<usize> = npy.shape().iter().map(|&d| d as usize).collect();
    if npy.order() == Order::Fortran && shape.len() > 1 {
        return Ok(None);
    }
    let bad = |e: npyz::DTypeError| e.to_string();
    let width = float_width(&npy)?;
    if npy.dtype().descr() == "'<f4'" {
        // What npyz would do value by value, 4 bytes at a time, without the
        // per-value call: the stream is right after the header.
        let buf = vec![0u8; BLOCK];
        return Ok(Some(NpyStream { shape, values: Values::F32Le { reader: npy.into_inner(), buf, at: 0, end: 0 } }));
    }
    let values: Box<dyn Iterator<Item = io::Result<f32>>> = match width {
        2 => Box::new(npy.data::<half::f16>().map_err(bad)?.map(|v| v.map(f32::from))),
        8 => Box::new(npy.data::<f64>().map_err(bad)?.map(|v| v.map(|v| v as f32))),
        _ => Box::new(npy.data::<f32>().map_err(bad)?),
    };
    Ok(Some(NpyStream { shape, values: Values::Other(values) }))
}

/// The width in bytes of a float dtype, or an error with a hint for others.
fn float_width<R: Read>(npy: &NpyFile<R>) -> Result<u64, String> {
    match npy.dtype() {
        DType::Plain(t) if t.type_char() == TypeChar::Float && matches!(t.size_field(), 2 | 4 | 8) => {
            Ok(t.size_field())
        }
        other => Err(format!(
            "array has dtype `{}`, expected float16, float32 or float64 (hint: save it with `.astype(np.float32)`)",
            other.descr()
        )),
    }
}

/// Loads a `.npy` file.
///
/// # Errors
/// A message naming what failed (missing file, bad format, dtype).
pub fn load_npy(path: &Path) -> Result<Array, String> {
    read_npy_file(open_file(path)?)
}

/// Loads every array of a `.npz` file, sorted by name.
///
/// # Errors
/// A message naming what failed.
pub fn load_npz(path: &Path) -> Result<Vec<(String, Array)>, String> {
    let names = npz_names(path)?;
    let wanted: Vec<&str> = names.iter().map(String::as_str).collect();
    load_npz_arrays(path, &wanted)
}

/// The names of the arrays in a `.npz` file, sorted, without reading any.
///
/// # Errors
/// A message naming what failed.
pub fn npz_names(path: &Path) -> Result<Vec<String>, String> {
    let archive = open_npz(path)?;
    let mut names: Vec<String> = archive.array_names().map(str::to_string).collect();
    names.sort();
    Ok(names)
}

fn open_npz(path: &Path) -> Result<npyz::npz::NpzArchive<io::BufReader<fs::File>>, String> {
    npyz::npz::NpzArchive::open(path).map_err(|e| format!("cannot open `{}` as .npz: {e}", path.display()))
}

/// Loads the arrays `names` of a `.npz` file, in that order; the others are
/// neither decompressed nor checked (a trace may carry arrays no input reads).
///
/// # Errors
/// A message naming what failed, or the array that is missing.
pub fn load_npz_arrays(path: &Path, names: &[&str]) -> Result<Vec<(String, Array)>, String> {
    let mut archive = open_npz(path)?;
    let mut out = Vec::new();
    for &name in names {
        let member = npyz::npz::file_name_from_array_name(name);
        let file = archive.zip_archive().by_name(&member).map_err(|e| format!("array `{name}`: {e}"))?;
        let len = file.size();
        let array = open(file, Some(len)).and_then(read_npy_file).map_err(|e| format!("array `{name}`: {e}"))?;
        out.push((name.to_string(), array));
    }
    Ok(out)
}

/// The bytes of a `uint8` array `name` of a `.npz` file (a hash it records),
/// or `None` if it has no such array.
///
/// # Errors
/// A message if the file is not a readable `.npz`, or the array is not a
/// one-dimensional `uint8` array of at most `max` bytes.
pub fn load_npz_bytes(path: &Path, name: &str, max: usize) -> Result<Option<Vec<u8>>, String> {
    let mut archive = open_npz(path)?;
    let member = npyz::npz::file_name_from_array_name(name);
    let Ok(file) = archive.zip_archive().by_name(&member) else { return Ok(None) };
    let len = file.size();
    let npy = open(file, Some(len)).map_err(|e| format!("array `{name}`: {e}"))?;
    if npy.dtype().descr() != "'|u1'" || npy.shape().len() != 1 || npy.shape()[0] > max as u64 {
        let (shape, dtype) = (npy.shape().to_vec(), npy.dtype().descr());
        return Err(format!("array `{name}` must be one axis of at most {max} uint8, not {shape:?} of {dtype}"));
    }
    values::<u8, _>(npy).map(Some).map_err(|e| format!("array `{name}`: {e}"))
}

/// Writes an `f32` array as `.npy` (C order).
///
/// # Errors
/// I/O errors.
pub fn write_npy(path: &Path, shape: &[usize], data: &[f32]) -> io::Result<()> {
    let shape: Vec<u64> = shape.iter().map(|&d| d as u64).collect();
    let mut file = io::BufWriter::new(fs::File::create(path)?);
    let mut w = npyz::WriteOptions::new().default_dtype().shape(&shape).writer(&mut file).begin_nd()?;
    w.extend(data.iter().copied())?;
    w.finish()
}

/// Writes several `f32` arrays as a `.npz` archive.
///
/// # Errors
/// I/O errors.
pub fn write_npz(path: &Path, arrays: &[(&str, &[usize], &[f32])]) -> io::Result<()> {
    let mut npz = npyz::npz::NpzWriter::create(path)?;
    for &(name, shape, data) in arrays {
        let shape: Vec<u64> = shape.iter().map(|&d| d as u64).collect();
        let mut w = npz.array::<f32>(name, Default::default())?.default_dtype().shape(&shape).begin_nd()?;
        w.extend(data.iter().copied())?;
        w.finish()?;
    }
    Ok(())
}

/// Writes a target `.npz` as `encode.py` does: the array `target` and, for a
/// patch-set target, the SHA-256 of the projection it was made through
/// (`projection_sha256`, 32 `uint8`), which the compiler checks.
///
/// # Errors
/// I/O errors.
pub fn write_target_npz(
    path: &Path,
    shape: &[usize],
    data: &[f32],
    projection_sha256: Option<&[u8; 32]>,
) -> io::Result<()> {
    let mut npz = npyz::npz::NpzWriter::create(path)?;
    let shape: Vec<u64> = shape.iter().map(|&d| d as u64).collect();
    let mut w = npz.array::<f32>("target", Default::default())?.default_dtype().shape(&shape).begin_nd()?;
    w.extend(data.iter().copied())?;
    w.finish()?;
    if let Some(hash) = projection_sha256 {
        let mut w =
            npz.array::<u8>("projection_sha256", Default::default())?.default_dtype().shape(&[32]).begin_nd()?;
        w.extend(hash.iter().copied())?;
        w.finish()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_npy_and_npz() {
        let dir = std::env::temp_dir().join(format!("etl-npy-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.npy");
        write_npy(&p, &[2, 3], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
        let a = load_npy(&p).unwrap();
        assert_eq!(a.shape, vec![2, 3]);
        assert_eq!(a.data, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let z = dir.join("a.npz");
        write_npz(&z, &[("x", &[2], &[1.0, 2.0]), ("y", &[1], &[3.0])]).unwrap();
        let all = load_npz(&z).unwrap();
        assert_eq!(all.len(), 2);
        assert_eq!(all[0].0, "x");
        assert_eq!(all[1].1.data, vec![3.0]);
        fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn float16_arrays_are_read_as_f32() {
        // np.save of np.array([1.0, -0.5, 0.333], dtype=np.float16): header, then 3 × u16.
        let header = b"{'descr': '<f2', 'fortran_order': False, 'shape': (3,), }";
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        let pad = 64 - (10 + header.len() + 1) % 64;
        let len = (header.len() + pad + 1) as u16;
        bytes.extend(len.to_le_bytes());
        bytes.extend(header);
        bytes.extend(std::iter::repeat_n(b' ', pad));
        bytes.push(b'\n');
        for v in [1.0f32, -0.5, 0.333] {
            bytes.extend(half::f16::from_f32(v).to_le_bytes());
        }
        let a = read_npy(io::Cursor::new(bytes)).unwrap();
        assert_eq!(a.shape, vec![3]);
        assert_eq!(a.data[..2], [1.0, -0.5]);
        assert!((a.data[2] - 0.333).abs() < 1e-3);
    }

    #[test]
    fn fortran_order_is_reordered() {
        // [[1,2,3],[4,5,6]] stored column-major.
        assert_eq!(fortran_to_c(&[2, 3], &[1.0, 4.0, 2.0, 5.0, 3.0, 6.0]), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    #[test]
    fn garbage_is_an_error() {
        assert!(read_npy(io::Cursor::new(b"not numpy at all")).is_err());
    }
}
