//! A small reader and writer for NumPy `.npy` arrays and `.npz` archives (a zip of `.npy` files).
//!
//! Supported: version 1.0–3.0 headers, little-endian floats (`f4`, `f8`) and integers (`i1`–`i8`,
//! `u1`–`u8`), C order.
//! Every value is read as `f64`; shapes are checked by the caller.

use std::io::{Cursor, Read, Write};

/// Errors from reading or writing `.npy` / `.npz` data.
#[derive(Debug, thiserror::Error)]
pub enum NpzError {
    /// The archive is not a readable zip.
    #[error("npz archive: {0}")]
    Zip(String),
    /// An array is missing.
    #[error("npz: missing array `{0}`")]
    Missing(String),
    /// An array is malformed or of an unsupported kind.
    #[error("npy `{key}`: {message}")]
    Npy {
        /// Array name.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// Writing failed.
    #[error("npz write: {0}")]
    Io(#[from] std::io::Error),
}

/// A decoded array: its shape and its values (as `f64`), C order.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// Dimensions.
    pub shape: Vec<usize>,
    /// Values, row-major.
    pub data: Vec<f64>,
    /// Whether the stored type was floating point (`<f4`, `<f8`) rather than integer.
    pub is_float: bool,
}

impl NpyArray {
    /// Row `i` of a 2-D array.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        let cols = *self.shape.get(1)?;
        self.data.get(i * cols..(i + 1) * cols)
    }
}

fn npy_err(key: &str, message: impl Into<String>) -> NpzError {
    NpzError::Npy {
        key: key.into(),
        message: message.into(),
    }
}

/// Parses one `.npy` file (format versions 1–3). `key` names the array in errors.
pub fn parse_npy(bytes: &[u8], key: &str) -> Result<NpyArray, NpzError> {
    let magic = bytes
        .get(..6)
        .ok_or_else(|| npy_err(key, "too short for .npy"))?;
    if magic != b"\x93NUMPY" {
        return Err(npy_err(key, "not a .npy array (bad magic)"));
    }
    let major = *bytes
        .get(6)
        .ok_or_else(|| npy_err(key, "truncated header"))?;
    let (header_len, header_start) = match major {
        1 => {
            let b = bytes
                .get(8..10)
                .ok_or_else(|| npy_err(key, "truncated header"))?;
            (u16::from_le_bytes([b[0], b[1]]) as usize, 10usize)
        }
        2 | 3 => {
            let b = bytes
                .get(8..12)
                .ok_or_else(|| npy_err(key, "truncated header"))?;
            (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize, 12)
        }
        v => return Err(npy_err(key, format!("unsupported .npy version {v}"))),
    };
    let header_end = header_start
        .checked_add(header_len)
        .ok_or_else(|| npy_err(key, "bad header length"))?;
    let header = bytes
        .get(header_start..header_end)
        .ok_or_else(|| npy_err(key, "truncated header"))?;
    let header = std::str::from_utf8(header).map_err(|_| npy_err(key, "header is not text"))?;
    let descr = dict_value(header, "descr").ok_or_else(|| npy_err(key, "header has no descr"))?;
    let descr = descr.trim().trim_matches(|c| c == '\'' || c == '"');
    let fortran = dict_value(header, "fortran_order")
        .ok_or_else(|| npy_err(key, "header has no fortran_order"))?;
    if fortran.trim().starts_with("True") {
        return Err(npy_err(
            key,
            "Fortran-order arrays are not supported; save in C order",
        ));
    }
    let shape_text =
        dict_value(header, "shape").ok_or_else(|| npy_err(key, "header has no shape"))?;
    let shape = parse_shape(shape_text).ok_or_else(|| npy_err(key, "unreadable shape"))?;
    let count = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| npy_err(key, "shape too large"))?;
    let (size, kind) = dtype(descr).ok_or_else(|| {
        npy_err(
            key,
            format!(
                "dtype {descr} not supported (need little-endian float/int, e.g. <f4, <f8, <i8)"
            ),
        )
    })?;
    let body = bytes.get(header_end..).unwrap_or(&[]);
    let needed = count
        .checked_mul(size)
        .ok_or_else(|| npy_err(key, "shape too large"))?;
    let body = body.get(..needed).ok_or_else(|| {
        npy_err(
            key,
            format!("data truncated: need {needed} bytes, have {}", body.len()),
        )
    })?;
    let data = body
        .chunks_exact(size)
        .map(|c| kind.read(c))
        .collect::<Vec<f64>>();
    Ok(NpyArray {
        shape,
        data,
        is_float: matches!(kind, Kind::F4 | Kind::F8),
    })
}

#[derive(Clone, Copy)]
enum Kind {
    F4,
    F8,
    I1,
    I2,
    I4,
    I8,
    U1,
    U2,
    U4,
    U8,
}

impl Kind {
    fn read(self, c: &[u8]) -> f64 {
        let mut b = [0u8; 8];
        for (d, s) in b.iter_mut().zip(c) {
            *d = *s;
        }
        match self {
            Kind::F4 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Kind::F8 => f64::from_le_bytes(b),
            Kind::I1 => b[0] as i8 as f64,
            Kind::I2 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Kind::I4 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Kind::I8 => i64::from_le_bytes(b) as f64,
            Kind::U1 => b[0] as f64,
            Kind::U2 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Kind::U4 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Kind::U8 => u64::from_le_bytes(b) as f64,
        }
    }
}

fn dtype(descr: &str) -> Option<(usize, Kind)> {
    Some(match descr {
        "<f4" => (4, Kind::F4),
        "<f8" => (8, Kind::F8),
        "|i1" | "<i1" => (1, Kind::I1),
        "<i2" => (2, Kind::I2),
        "<i4" => (4, Kind::I4),
        "<i8" => (8, Kind::I8),
        "|u1" | "<u1" => (1, Kind::U1),
        "<u2" => (2, Kind::U2),
        "<u4" => (4, Kind::U4),
        "<u8" => (8, Kind::U8),
        _ => return None,
    })
}

/// The raw text of `key`'s value in a Python dict literal (up to the next top-level comma).
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let quoted = [format!("'{key}'"), format!("\"{key}\"")];
    let start = quoted
        .iter()
        .find_map(|q| header.find(q.as_str()).map(|i| i + q.len()))?;
    let rest = header.get(start..)?;
    let colon = rest.find(':')?;
    let rest = rest.get(colon + 1..)?;
    let mut depth = 0i32;
    for (i, ch) in rest.char_indices() {
        match ch {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' | '}' if depth == 0 => return rest.get(..i),
            _ => {}
        }
    }
    Some(rest)
}

fn parse_shape(text: &str) -> Option<Vec<usize>> {
    let inner = text.trim().strip_prefix('(')?.strip_suffix(')')?;
    inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.trim_end_matches('L').parse::<usize>().ok())
        .collect()
}

/// An opened `.npz` archive.
pub struct Npz<'a> {
    archive: zip::ZipArchive<Cursor<&'a [u8]>>,
}

impl<'a> Npz<'a> {
    /// Opens an archive from its bytes.
    pub fn new(bytes: &'a [u8]) -> Result<Self, NpzError> {
        let archive = zip::ZipArchive::new(Cursor::new(bytes))
            .map_err(|e| NpzError::Zip(format!("not a zip/npz archive: {e}")))?;
        Ok(Self { archive })
    }

    /// Reads array `key` (stored as `key.npy`).
    pub fn array(&mut self, key: &str) -> Result<NpyArray, NpzError> {
        let mut file = self
            .archive
            .by_name(&format!("{key}.npy"))
            .map_err(|_| NpzError::Missing(key.into()))?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes)
            .map_err(|e| npy_err(key, format!("cannot read: {e}")))?;
        parse_npy(&bytes, key)
    }
}

/// An array to write: little-endian `f4` or `i4`.
pub enum NpyData<'a> {
    /// 32-bit floats.
    F32(&'a [f32]),
    /// 32-bit signed integers.
    I32(&'a [i32]),
}

/// Encodes one `.npy` file (version 1.0).
pub fn encode_npy(shape: &[usize], data: &NpyData<'_>) -> Vec<u8> {
    let descr = match data {
        NpyData::F32(_) => "<f4",
        NpyData::I32(_) => "<i4",
    };
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape_text = match dims.len() {
        1 => format!("({},)", dims.join("")),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape_text}, }}");
    // Pad so that the data starts on a multiple of 64 bytes.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    match data {
        NpyData::F32(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        NpyData::I32(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
    }
    out
}

/// Encodes a deflated `.npz` archive of `(name, shape, data)` arrays (names without `.npy`).
pub fn encode_npz(arrays: &[(&str, Vec<usize>, NpyData<'_>)]) -> Result<Vec<u8>, NpzError> {
    let mut writer = zip::ZipWriter::new(Cursor::new(Vec::new()));
    // A fixed timestamp keeps the archive bytes deterministic.
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default());
    for (name, shape, data) in arrays {
        writer
            .start_file(format!("{name}.npy"), options)
            .map_err(|e| NpzError::Zip(e.to_string()))?;
        writer.write_all(&encode_npy(shape, data))?;
    }
    let cursor = writer.finish().map_err(|e| NpzError::Zip(e.to_string()))?;
    Ok(cursor.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npz_round_trips_f32_and_i32() {
        let f = [1.5f32, -2.0, 3.25, 0.0, 7.0, 8.5];
        let i = [3i32, -4, 5, 6];
        let bytes = encode_npz(&[
            ("a", vec![2, 3], NpyData::F32(&f)),
            ("b", vec![4], NpyData::I32(&i)),
        ])
        .unwrap();
        let mut npz = Npz::new(&bytes).unwrap();
        let a = npz.array("a").unwrap();
        assert_eq!(a.shape, vec![2, 3]);
        assert_eq!(a.row(1).unwrap(), &[0.0, 7.0, 8.5]);
        let b = npz.array("b").unwrap();
        assert_eq!(b.shape, vec![4]);
        assert_eq!(b.data, vec![3.0, -4.0, 5.0, 6.0]);
        assert!(matches!(npz.array("c"), Err(NpzError::Missing(_))));
        // Deterministic bytes.
        let again = encode_npz(&[
            ("a", vec![2, 3], NpyData::F32(&f)),
            ("b", vec![4], NpyData::I32(&i)),
        ])
        .unwrap();
        assert_eq!(bytes, again);
    }

    #[test]
    fn bad_npy_is_an_error_not_a_panic() {
        assert!(parse_npy(b"hello world", "x").is_err());
        let mut good = encode_npy(&[3], &NpyData::F32(&[1.0, 2.0, 3.0]));
        good.truncate(good.len() - 2);
        assert!(parse_npy(&good, "x").is_err());
        let text = encode_npy(&[2], &NpyData::F32(&[1.0, 2.0]));
        let text = String::from_utf8_lossy(&text).replace("<f4", ">f4");
        assert!(parse_npy(text.as_bytes(), "x").is_err());
    }

    fn npy(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
        let mut header =
            format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        out.extend_from_slice(data);
        out
    }

    #[test]
    fn reads_f4_f8_and_ints() {
        let f: Vec<u8> = [1.5f32, -2.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let a = parse_npy(&npy("<f4", "(2,)", &f), "a").unwrap();
        assert_eq!(a.shape, vec![2]);
        assert_eq!(a.data, vec![1.5, -2.0]);
        let d: Vec<u8> = [1.0f64, 2.0, 3.0, 4.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let b = parse_npy(&npy("<f8", "(2, 2)", &d), "b").unwrap();
        assert_eq!(b.shape, vec![2, 2]);
        assert_eq!(b.data[3], 4.0);
        let i: Vec<u8> = [-1i64, 7].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(
            parse_npy(&npy("<i8", "(2,)", &i), "c").unwrap().data,
            vec![-1.0, 7.0]
        );
    }

    #[test]
    fn rejects_big_endian_fortran_and_truncation() {
        let d = [0u8; 16];
        assert!(parse_npy(&npy(">f8", "(2,)", &d), "x").is_err());
        let mut h = npy("<f8", "(2,)", &d);
        let text = String::from_utf8_lossy(&h).replace("False", "True ");
        h = text.into_bytes();
        assert!(parse_npy(&h, "x").is_err());
        assert!(parse_npy(&npy("<f8", "(3,)", &d), "x").is_err());
        assert!(parse_npy(b"\x93NUM", "x").is_err());
    }
}
