//! Reading numpy's `.npy` arrays of floats (versions 1-3; little- or big-endian float64 or
//! float32; C or Fortran order; one or two dimensions), as `numpy.save` writes them.

use std::io::Read;
use std::path::Path;

/// A float array read from a `.npy` file, in C (row-major) order.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NpyArray {
    /// Rows and columns; a one-dimensional array has one column.
    pub(crate) shape: (usize, usize),
    /// Whether the file's array had one dimension.
    pub(crate) one_dimensional: bool,
    pub(crate) data: Vec<f64>,
}

impl NpyArray {
    /// The shape as numpy writes it: `(5,)` or `(5, 3)`.
    pub(crate) fn shape_text(&self) -> String {
        if self.one_dimensional { format!("({},)", self.shape.0) } else { format!("{:?}", self.shape) }
    }
}

/// Reads `path`, refusing arrays of more than `max_values` numbers, or whose file is shorter or
/// longer than its header says, before allocating for their data. The error is a sentence for
/// a person.
pub(crate) fn read_npy(path: &Path, max_values: usize) -> Result<NpyArray, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let file_len = file.metadata().map_err(|e| format!("cannot read: {e}"))?.len();
    let mut reader = std::io::BufReader::new(file);
    let mut magic = [0u8; 8];
    reader
        .read_exact(&mut magic)
        .map_err(|_| "not a .npy file: shorter than its 8-byte magic".to_string())?;
    if &magic[..6] != b"\x93NUMPY" {
        return Err("not a .npy file (it does not start with \\x93NUMPY)".into());
    }
    let header_len = match magic[6] {
        1 => {
            let mut b = [0u8; 2];
            reader.read_exact(&mut b).map_err(|_| "a .npy header cut short".to_string())?;
            u16::from_le_bytes(b) as usize
        }
        2 | 3 => {
            let mut b = [0u8; 4];
            reader.read_exact(&mut b).map_err(|_| "a .npy header cut short".to_string())?;
            u32::from_le_bytes(b) as usize
        }
        v => return Err(format!("a .npy file of version {v}, expected version 1, 2 or 3")),
    };
    if header_len > 1 << 20 {
        return Err(format!("a .npy header of {header_len} bytes, expected at most 1 MiB"));
    }
    let mut header = vec![0u8; header_len];
    reader.read_exact(&mut header).map_err(|_| "a .npy header cut short".to_string())?;
    let header = String::from_utf8_lossy(&header);
    let descr = quoted_value(&header, "descr").ok_or("a .npy header without 'descr'")?;
    let (width, big_endian) = match descr.as_str() {
        "<f8" | "=f8" => (8, false),
        ">f8" => (8, true),
        "<f4" | "=f4" => (4, false),
        ">f4" => (4, true),
        other => {
            return Err(format!("an array of dtype '{other}', expected float64 or float32 ('<f8', '<f4')"));
        }
    };
    let fortran = match raw_value(&header, "fortran_order").as_deref() {
        Some("False") => false,
        Some("True") => true,
        _ => return Err("a .npy header without fortran_order True or False".into()),
    };
    let shape = shape(&header).ok_or("a .npy header without a readable 'shape'")?;
    let (rows, cols, one_dimensional) = match shape.as_slice() {
        [n] => (*n, 1, true),
        [n, d] => (*n, *d, false),
        other => return Err(format!("an array of {} dimensions, expected 1 or 2", other.len())),
    };
    let count = rows
        .checked_mul(cols)
        .filter(|&c| c <= max_values)
        .ok_or_else(|| format!("an array of {rows} x {cols} numbers, more than the {max_values} allowed"))?;
    // The data's length is known before any of it is read: a short or long file is refused
    // without allocating what its header claims.
    let offset = magic.len() as u64 + if magic[6] == 1 { 2 } else { 4 } + header_len as u64;
    let expected = (count as u64).saturating_mul(width as u64);
    if file_len.saturating_sub(offset) < expected {
        return Err(format!("the header promises {count} numbers, but the file ends before them"));
    }
    if file_len - offset > expected {
        return Err(format!("the file holds more than the {count} numbers its header gives"));
    }
    let mut data = Vec::with_capacity(count);
    let mut chunk = vec![0u8; width * 8192];
    while data.len() < count {
        let take = (count - data.len()).min(8192) * width;
        reader
            .read_exact(&mut chunk[..take])
            .map_err(|_| format!("the header promises {count} numbers, but the file ends before them"))?;
        data.extend(chunk[..take].chunks_exact(width).map(|b| match (width, big_endian) {
            (8, false) => f64::from_le_bytes(b.try_into().expect("8 bytes")),
            (8, true) => f64::from_be_bytes(b.try_into().expect("8 bytes")),
            (_, false) => f32::from_le_bytes(b.try_into().expect("4 bytes")) as f64,
            (_, true) => f32::from_be_bytes(b.try_into().expect("4 bytes")) as f64,
        }));
    }
    if fortran && rows > 1 && cols > 1 {
        let column_major = std::mem::take(&mut data);
        data = vec![0.0; count];
        for c in 0..cols {
            for r in 0..rows {
                data[r * cols + c] = column_major[c * rows + r];
            }
        }
    }
    Ok(NpyArray { shape: (rows, cols), one_dimensional, data })
}

/// The text after `'key':`, up to the next comma or brace, trimmed.
fn raw_value(header: &str, key: &str) -> Option<String> {
    let at = header.find(&format!("'{key}'"))? + key.len() + 2;
    let rest = header[at..].trim_start().strip_prefix(':')?.trim_start();
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    Some(rest[..end].trim().to_string())
}

/// The quoted string after `'key':`.
fn quoted_value(header: &str, key: &str) -> Option<String> {
    let raw = raw_value(header, key)?;
    let inner = raw.strip_prefix('\'')?.strip_suffix('\'')?;
    Some(inner.to_string())
}

/// The tuple after `'shape':`, as numbers.
fn shape(header: &str) -> Option<Vec<usize>> {
    let at = header.find("'shape'")? + "'shape'".len();
    let rest = header[at..].trim_start().strip_prefix(':')?.trim_start().strip_prefix('(')?;
    let inner = &rest[..rest.find(')')?];
    inner.split(',').map(str::trim).filter(|s| !s.is_empty()).map(|s| s.parse().ok()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `name` in this test process's folder.
    fn at(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("evoi-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn write(name: &str, header: &str, data: &[u8]) -> std::path::PathBuf {
        let path = at(name);
        evoi_testkit::write_npy_raw(&path, header, data).unwrap();
        path
    }

    fn f8(values: &[f64]) -> Vec<u8> {
        values.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    #[test]
    fn reads_c_and_fortran_order_and_float32() {
        let c = write(
            "c.npy",
            "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }",
            &f8(&[1., 2., 3., 4., 5., 6.]),
        );
        let a = read_npy(&c, 100).unwrap();
        assert_eq!(
            (a.shape, a.one_dimensional, a.data.as_slice()),
            ((2, 3), false, &[1., 2., 3., 4., 5., 6.][..])
        );
        // The same matrix stored column by column.
        let f = write(
            "f.npy",
            "{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }",
            &f8(&[1., 4., 2., 5., 3., 6.]),
        );
        assert_eq!(read_npy(&f, 100).unwrap().data, [1., 2., 3., 4., 5., 6.]);
        let bytes: Vec<u8> = [0.5f32, -2.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let one = write("one.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }", &bytes);
        let a = read_npy(&one, 100).unwrap();
        assert_eq!((a.shape, a.one_dimensional, a.data.as_slice()), ((2, 1), true, &[0.5, -2.0][..]));
    }

    #[test]
    fn reads_version_2_headers_and_big_endian_numbers() {
        let header = "{'descr': '>f8', 'fortran_order': False, 'shape': (3,), }\n";
        let mut bytes = b"\x93NUMPY\x02\x00".to_vec();
        bytes.extend((header.len() as u32).to_le_bytes());
        bytes.extend(header.as_bytes());
        bytes.extend([1.5f64, -2.0, 1e300].iter().flat_map(|v| v.to_be_bytes()));
        let path = at("v2.npy");
        std::fs::write(&path, bytes).unwrap();
        let a = read_npy(&path, 100).unwrap();
        assert_eq!((a.shape_text(), a.data.as_slice()), ("(3,)".to_string(), &[1.5, -2.0, 1e300][..]));
    }

    #[test]
    fn refuses_what_it_cannot_read_with_a_reason() {
        let cases = [
            (
                "int.npy",
                "{'descr': '<i8', 'fortran_order': False, 'shape': (1,), }",
                f8(&[1.0]),
                "dtype '<i8'",
            ),
            (
                "short.npy",
                "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }",
                f8(&[1.0]),
                "ends before",
            ),
            (
                "long.npy",
                "{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }",
                f8(&[1.0, 2.0]),
                "more than",
            ),
            (
                "big.npy",
                "{'descr': '<f8', 'fortran_order': False, 'shape': (1000, 1000), }",
                f8(&[1.0]),
                "allowed",
            ),
            (
                "3d.npy",
                "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1, 1), }",
                f8(&[1.0]),
                "3 dimensions",
            ),
        ];
        for (name, header, data, expected) in cases {
            let err = read_npy(&write(name, header, &data), 100).unwrap_err();
            assert!(err.contains(expected), "{name}: {err}");
        }
        // A header promising far more than the file holds is refused before anything that size
        // is allocated; a zero-size Fortran array of a huge second dimension reads at once.
        let claims = write(
            "claims.npy",
            "{'descr': '<f8', 'fortran_order': False, 'shape': (1000000, 1000), }",
            &f8(&[1.0]),
        );
        assert!(read_npy(&claims, usize::MAX).unwrap_err().contains("ends before"));
        let empty = write(
            "empty.npy",
            "{'descr': '<f8', 'fortran_order': True, 'shape': (0, 18446744073709551615), }",
            &[],
        );
        assert_eq!(read_npy(&empty, 100).unwrap().data, Vec::<f64>::new());
        let path = at("text.npy");
        std::fs::write(&path, "not numpy").unwrap();
        assert!(read_npy(&path, 100).unwrap_err().contains("not a .npy file"));
    }
}
