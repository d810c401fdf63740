//! The ROS 2 messages an MCAP trace's input topics may carry, decoded from
//! their CDR bytes into a frame's floats.
//!
//! An embedding is a `std_msgs/msg/Float32MultiArray` (what `tools/encoder`
//! writes: ROS 2's standard array message, which every ROS tool can play and
//! Foxglove can plot); a scalar input may also be a `std_msgs/msg/Float32` or
//! `Float64`. Every read is bounds-checked: a crafted message is an error that
//! says which field is wrong, never a panic or a large allocation.

use etl_runtime::table::InputKind;

/// A message type an input topic may carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Message {
    /// `std_msgs/msg/Float32MultiArray`: any input; its layout, if it gives
    /// dimensions, must match the input's shape.
    Float32MultiArray,
    /// `std_msgs/msg/Float32`: a scalar input.
    Float32,
    /// `std_msgs/msg/Float64`: a scalar input (rounded to `f32`, as every
    /// input is).
    Float64,
}

/// At most this many layout dimensions: a frame is at most `(patches, dims)`,
/// with leading 1s allowed.
const MAX_DIMS: u32 = 8;

impl Message {
    /// Every supported message.
    pub const ALL: [Message; 3] = [Message::Float32MultiArray, Message::Float32, Message::Float64];

    /// Its ROS 2 type name, as an MCAP schema names it.
    pub fn name(self) -> &'static str {
        match self {
            Message::Float32MultiArray => "std_msgs/msg/Float32MultiArray",
            Message::Float32 => "std_msgs/msg/Float32",
            Message::Float64 => "std_msgs/msg/Float64",
        }
    }

    /// The message a schema name denotes (`std_msgs/msg/Float32` or the ROS 1
    /// style `std_msgs/Float32`).
    pub fn from_schema(name: &str) -> Option<Message> {
        Message::ALL.into_iter().find(|m| m.name() == name || m.name().replace("/msg/", "/") == name)
    }

    /// Whether an input of `kind` can be read from this message.
    pub fn fits(self, kind: InputKind) -> bool {
        match self {
            Message::Float32MultiArray => true,
            Message::Float32 | Message::Float64 => matches!(kind, InputKind::Scalar),
        }
    }

    /// Decodes one CDR-encoded message into `out` (`kind.len()` floats).
    ///
    /// # Errors
    /// What is wrong with the bytes: cut short, an unknown encapsulation, a
    /// layout or length that does not match `kind`.
    pub fn decode(self, data: &[u8], kind: InputKind, out: &mut [f32]) -> Result<(), String> {
        let mut cdr = Cdr::new(data)?;
        match self {
            Message::Float32 => out[0] = cdr.f32()?,
            Message::Float64 => out[0] = cdr.f64()? as f32,
            Message::Float32MultiArray => {
                let dims = cdr.u32()?;
                if dims > MAX_DIMS {
                    return Err(format!("its layout has {dims} dimensions (at most {MAX_DIMS})"));
                }
                let mut shape = [0u32; MAX_DIMS as usize];
                for size in shape.iter_mut().take(dims as usize) {
                    cdr.skip_string()?;
                    *size = cdr.u32()?;
                    let _stride = cdr.u32()?;
                }
                let shape = &shape[..dims as usize];
                if !shape.is_empty() && !shape_fits(shape, kind) {
                    return Err(format!(
                        "its layout has shape {shape:?}, the input needs {}",
                        super::expected_shape(kind)
                    ));
                }
                let offset = cdr.u32()? as usize;
                let count = cdr.u32()? as usize;
                let want = kind.len();
                if count.checked_sub(offset) != Some(want) {
                    return Err(format!(
                        "it holds {count} floats from offset {offset}, the input needs {want} ({})",
                        super::expected_shape(kind)
                    ));
                }
                for _ in 0..offset {
                    cdr.f32()?;
                }
                for v in out.iter_mut().take(want) {
                    *v = cdr.f32()?;
                }
            }
        }
        Ok(())
    }
}

/// A `std_msgs/msg/Float32MultiArray` in little-endian CDR, as ROS 2 and
/// `tools/encoder` write it: one layout dimension per `shape` entry
/// (outermost first, labelled `d0`, `d1`, ...), then `values`.
///
/// ```
/// use etl_compiler::trace::ros2::{Message, float32_multi_array};
/// use etl_runtime::table::InputKind;
///
/// let bytes = float32_multi_array(&[3], &[0.6, 0.8, 0.0]);
/// let mut frame = [0.0; 3];
/// Message::Float32MultiArray.decode(&bytes, InputKind::Vector { dims: 3 }, &mut frame).unwrap();
/// assert_eq!(frame, [0.6, 0.8, 0.0]);
/// ```
pub fn float32_multi_array(shape: &[u32], values: &[f32]) -> Vec<u8> {
    let mut b = vec![0, 1, 0, 0];
    let pad = |b: &mut Vec<u8>| b.resize(4 + (b.len() - 4).next_multiple_of(4), 0);
    b.extend((shape.len() as u32).to_le_bytes());
    for (i, size) in shape.iter().enumerate() {
        let stride: u32 = shape[i..].iter().product();
        let label = format!("d{i}\0");
        b.extend((label.len() as u32).to_le_bytes());
        b.extend(label.as_bytes());
        pad(&mut b);
        b.extend(size.to_le_bytes());
        b.extend(stride.to_le_bytes());
    }
    b.extend(0u32.to_le_bytes());
    b.extend((values.len() as u32).to_le_bytes());
    for v in values {
        b.extend(v.to_le_bytes());
    }
    b
}

/// Whether a layout's dimension sizes (outermost first) are `kind`'s shape
/// for one frame, leading 1s aside.
fn shape_fits(shape: &[u32], kind: InputKind) -> bool {
    let first = shape.iter().position(|&s| s != 1).unwrap_or(shape.len());
    match (kind, &shape[first..]) {
        (InputKind::Scalar, []) => true,
        (InputKind::Vector { dims }, [d]) => *d == dims,
        (InputKind::Patches { patches, dims }, [p, d]) => *p == patches && *d == dims,
        (InputKind::Patches { patches: 1, dims }, [d]) => *d == dims,
        _ => false,
    }
}

/// A reader over a CDR message body (after its 4-byte encapsulation header:
/// alignment counts from there).
struct Cdr<'a> {
    body: &'a [u8],
    at: usize,
    big_endian: bool,
    /// The largest alignment: 8 in classic CDR, 4 in XCDR2.
    max_align: usize,
}

impl<'a> Cdr<'a> {
    fn new(data: &'a [u8]) -> Result<Cdr<'a>, String> {
        let Some((header, body)) = data.split_first_chunk::<4>() else {
            return Err(format!("it is {} bytes, shorter than a CDR header", data.len()));
        };
        let (big_endian, max_align) = match [header[0], header[1]] {
            [0, 0] => (true, 8),
            [0, 1] => (false, 8),
            [0, 6] => (true, 4),
            [0, 7] => (false, 4),
            id => return Err(format!("its CDR encapsulation {id:02x?} is not plain CDR or XCDR2")),
        };
        Ok(Cdr { body, at: 0, big_endian, max_align })
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let align = N.min(self.max_align);
        let start = self.at.next_multiple_of(align);
        let bytes = self
            .body
            .get(start..)
            .and_then(|rest| rest.first_chunk::<N>())
            .ok_or_else(|| format!("it is cut short at byte {}", 4 + start))?;
        self.at = start + N;
        Ok(*bytes)
    }

    fn u32(&mut self) -> Result<u32, String> {
        let b = self.take::<4>()?;
        Ok(if self.big_endian { u32::from_be_bytes(b) } else { u32::from_le_bytes(b) })
    }

    fn f32(&mut self) -> Result<f32, String> {
        let b = self.take::<4>()?;
        Ok(if self.big_endian { f32::from_be_bytes(b) } else { f32::from_le_bytes(b) })
    }

    fn f64(&mut self) -> Result<f64, String> {
        let b = self.take::<8>()?;
        Ok(if self.big_endian { f64::from_be_bytes(b) } else { f64::from_le_bytes(b) })
    }

    /// A string: its length (with the terminating NUL), then its bytes.
    fn skip_string(&mut self) -> Result<(), String> {
        let len = self.u32()? as usize;
        let end = self.at.checked_add(len).filter(|&end| end <= self.body.len());
        self.at = end.ok_or_else(|| format!("a label of {len} bytes runs past its end"))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`float32_multi_array`] with `offset` unused floats before the values.
    fn with_offset(shape: &[u32], offset: u32, values: &[f32]) -> Vec<u8> {
        let mut padded = vec![9.0; offset as usize];
        padded.extend_from_slice(values);
        let mut b = float32_multi_array(shape, &padded);
        // data_offset is the word before the data's length.
        let at = b.len() - 4 * padded.len() - 8;
        b[at..at + 4].copy_from_slice(&offset.to_le_bytes());
        b
    }

    #[test]
    fn decodes_arrays_of_every_shape_and_refuses_wrong_ones() {
        let kind = InputKind::Patches { patches: 2, dims: 3 };
        let values = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let mut out = [0.0; 6];
        for shape in [&[][..], &[2, 3], &[1, 2, 3]] {
            Message::Float32MultiArray.decode(&float32_multi_array(shape, &values), kind, &mut out).unwrap();
            assert_eq!(out, values);
        }
        let offset = with_offset(&[2, 3], 2, &values);
        Message::Float32MultiArray.decode(&offset, kind, &mut out).unwrap();
        assert_eq!(out, values);
        let err = Message::Float32MultiArray.decode(&float32_multi_array(&[3, 2], &values), kind, &mut out);
        assert_eq!(err.unwrap_err(), "its layout has shape [3, 2], the input needs (n, 2, 3)");
        let err = Message::Float32MultiArray.decode(&float32_multi_array(&[], &values[..5]), kind, &mut out);
        assert!(err.unwrap_err().contains("holds 5 floats"));
    }

    #[test]
    fn a_cut_or_crafted_message_is_an_error() {
        let kind = InputKind::Vector { dims: 3 };
        let good = float32_multi_array(&[3], &[1.0, 2.0, 3.0]);
        let mut out = [0.0; 3];
        for cut in 0..good.len() {
            assert!(Message::Float32MultiArray.decode(&good[..cut], kind, &mut out).is_err(), "cut at {cut}");
        }
        // A label length that points far past the end; a huge dimension count.
        let mut label = good.clone();
        label[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(Message::Float32MultiArray.decode(&label, kind, &mut out).unwrap_err().contains("runs past"));
        let mut dims = good.clone();
        dims[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(Message::Float32MultiArray.decode(&dims, kind, &mut out).unwrap_err().contains("dimensions"));
        let mut encapsulation = good;
        encapsulation[1] = 2;
        assert!(Message::Float32MultiArray.decode(&encapsulation, kind, &mut out).unwrap_err().contains("CDR"));
    }

    #[test]
    fn scalars_in_both_byte_orders() {
        let mut out = [0.0];
        Message::Float32.decode(&[0, 1, 0, 0, 0, 0, 0x80, 0x3f], InputKind::Scalar, &mut out).unwrap();
        assert_eq!(out[0], 1.0);
        let mut be = vec![0, 0, 0, 0];
        be.extend(2.5f64.to_be_bytes());
        Message::Float64.decode(&be, InputKind::Scalar, &mut out).unwrap();
        assert_eq!(out[0], 2.5);
        assert!(!Message::Float32.fits(InputKind::Vector { dims: 2 }));
        assert_eq!(Message::from_schema("std_msgs/Float64"), Some(Message::Float64));
    }
}
