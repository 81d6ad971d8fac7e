//! A small `.npy` parser: little-endian numeric arrays in C order, converted to f64.

use super::BodyError;

/// A numeric array read from a `.npy` file.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NpyArray {
    /// Shape, outermost first.
    pub shape: Vec<usize>,
    /// Values in C (row-major) order.
    pub data: Vec<f64>,
    /// Whether the stored type was floating point (`<f4`, `<f8`) rather than integer.
    pub is_float: bool,
}

fn err(key: &str, msg: impl core::fmt::Display) -> BodyError {
    BodyError::Npz(format!("{key}: {msg}"))
}

/// Parses one `.npy` file (format versions 1–3). `key` names the array in errors.
pub(crate) fn parse(bytes: &[u8], key: &str) -> Result<NpyArray, BodyError> {
    let magic = bytes
        .get(..6)
        .ok_or_else(|| err(key, "too short for .npy"))?;
    if magic != b"\x93NUMPY" {
        return Err(err(key, "not a .npy array (bad magic)"));
    }
    let major = *bytes.get(6).ok_or_else(|| err(key, "truncated header"))?;
    let (header_len, header_start) = match major {
        1 => {
            let b = bytes
                .get(8..10)
                .ok_or_else(|| err(key, "truncated header"))?;
            (u16::from_le_bytes([b[0], b[1]]) as usize, 10usize)
        }
        2 | 3 => {
            let b = bytes
                .get(8..12)
                .ok_or_else(|| err(key, "truncated header"))?;
            (u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize, 12)
        }
        v => return Err(err(key, format!("unsupported .npy version {v}"))),
    };
    let header_end = header_start
        .checked_add(header_len)
        .ok_or_else(|| err(key, "bad header length"))?;
    let header = bytes
        .get(header_start..header_end)
        .ok_or_else(|| err(key, "truncated header"))?;
    let header = core::str::from_utf8(header).map_err(|_| err(key, "header is not text"))?;
    let descr = dict_value(header, "descr").ok_or_else(|| err(key, "header has no descr"))?;
    let descr = descr.trim().trim_matches(|c| c == '\'' || c == '"');
    let fortran = dict_value(header, "fortran_order")
        .ok_or_else(|| err(key, "header has no fortran_order"))?;
    if fortran.trim().starts_with("True") {
        return Err(err(
            key,
            "Fortran-order arrays are not supported; save in C order",
        ));
    }
    let shape_text = dict_value(header, "shape").ok_or_else(|| err(key, "header has no shape"))?;
    let shape = parse_shape(shape_text).ok_or_else(|| err(key, "unreadable shape"))?;
    let count = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| err(key, "shape too large"))?;
    let (size, kind) = dtype(descr).ok_or_else(|| {
        err(
            key,
            format!(
                "dtype {descr} not supported (need little-endian float/int, e.g. <f4, <f8, <i8)"
            ),
        )
    })?;
    let body = bytes.get(header_end..).unwrap_or(&[]);
    let needed = count
        .checked_mul(size)
        .ok_or_else(|| err(key, "shape too large"))?;
    let body = body.get(..needed).ok_or_else(|| {
        err(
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

#[cfg(test)]
mod tests {
    use super::*;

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
        let a = parse(&npy("<f4", "(2,)", &f), "a").unwrap();
        assert_eq!(a.shape, vec![2]);
        assert_eq!(a.data, vec![1.5, -2.0]);
        let d: Vec<u8> = [1.0f64, 2.0, 3.0, 4.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let b = parse(&npy("<f8", "(2, 2)", &d), "b").unwrap();
        assert_eq!(b.shape, vec![2, 2]);
        assert_eq!(b.data[3], 4.0);
        let i: Vec<u8> = [-1i64, 7].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(
            parse(&npy("<i8", "(2,)", &i), "c").unwrap().data,
            vec![-1.0, 7.0]
        );
    }

    #[test]
    fn rejects_big_endian_fortran_and_truncation() {
        let d = [0u8; 16];
        assert!(parse(&npy(">f8", "(2,)", &d), "x").is_err());
        let mut h = npy("<f8", "(2,)", &d);
        let text = String::from_utf8_lossy(&h).replace("False", "True ");
        h = text.into_bytes();
        assert!(parse(&h, "x").is_err());
        assert!(parse(&npy("<f8", "(3,)", &d), "x").is_err());
        assert!(parse(b"\x93NUM", "x").is_err());
    }
}
