//! numpy `.npy` / `.npz` files of `f16`, `f32` or `f64`, read into `f32` in C order.

use npyz::{DType, NpyFile, Order, TypeChar, WriterBuilder};
use std::fs;
use std::io::{self, Read};

use std::path::Path;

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
    read_npy_file(NpyFile::new(reader).map_err(|e| format!("not a valid .npy file: {e}"))?)
}

fn read_npy_file<R: Read>(npy: NpyFile<R>) -> Result<Array, String> {
    let shape: Vec<usize> = npy.shape().iter().map(|&d| d as usize).collect();
    let order = npy.order();
    let width = match npy.dtype() {
        DType::Plain(t) if t.type_char() == TypeChar::Float && matches!(t.size_field(), 2 | 4 | 8) => t.size_field(),
        other => {
            return Err(format!(
                "array has dtype `{}`, expected float16, float32 or float64 (hint: save it with `.astype(np.float32)`)",
                other.descr()
            ));
        }
    };
    let bad = |e: io::Error| format!("cannot read the array data: {e}");
    let data: Vec<f32> = match width {
        2 => npy.into_vec::<half::f16>().map_err(bad)?.into_iter().map(f32::from).collect(),
        8 => npy.into_vec::<f64>().map_err(bad)?.into_iter().map(|v| v as f32).collect(),
        _ => npy.into_vec::<f32>().map_err(bad)?,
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

/// Loads a `.npy` file.
///
/// # Errors
/// A message naming what failed (missing file, bad format, dtype).
pub fn load_npy(path: &Path) -> Result<Array, String> {
    let file = fs::File::open(path).map_err(|e| format!("cannot open `{}`: {e}", path.display()))?;
    read_npy(io::BufReader::new(file))
}

/// Loads every array of a `.npz` file, sorted by name.
///
/// # Errors
/// A message naming what failed.
pub fn load_npz(path: &Path) -> Result<Vec<(String, Array)>, String> {
    let mut archive =
        npyz::npz::NpzArchive::open(path).map_err(|e| format!("cannot open `{}` as .npz: {e}", path.display()))?;
    let mut names: Vec<String> = archive.array_names().map(str::to_string).collect();
    names.sort();
    let mut out = Vec::new();
    for name in names {
        let file = archive
            .by_name(&name)
            .map_err(|e| format!("array `{name}` is not a valid .npy: {e}"))?
            .ok_or_else(|| format!("array `{name}` disappeared from the archive"))?;
        let array = read_npy_file(file).map_err(|e| format!("array `{name}`: {e}"))?;
        out.push((name, array));
    }
    Ok(out)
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
