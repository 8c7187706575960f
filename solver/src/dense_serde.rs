//! Dense matrices in packages, read with their sizes checked (`#[serde(with = …)]`).
//!
//! nalgebra reads a `DMatrix` as (entries, rows, columns) and compares rows × columns with
//! the entry count without guarding the product: in a package whose sizes were edited the
//! product can overflow (a panic with overflow checks, and without them a matrix that
//! claims more entries than it holds). Here a matrix is `{rows, cols, data}` (column-major)
//! and is accepted only when rows × columns is representable and equals the entry count.

use nalgebra::DMatrix;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

#[derive(Serialize)]
struct DenseRef<'a> {
    rows: usize,
    cols: usize,
    data: &'a [f64],
}

#[derive(Deserialize)]
struct Dense {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Dense {
    fn into_matrix(self) -> Result<DMatrix<f64>, String> {
        match self.rows.checked_mul(self.cols) {
            Some(n) if n == self.data.len() => {
                Ok(DMatrix::from_vec(self.rows, self.cols, self.data))
            }
            _ => Err(format!(
                "a {} × {} matrix with {} entries",
                self.rows,
                self.cols,
                self.data.len()
            )),
        }
    }
}

fn as_ref(m: &DMatrix<f64>) -> DenseRef<'_> {
    DenseRef {
        rows: m.nrows(),
        cols: m.ncols(),
        data: m.as_slice(),
    }
}

/// One matrix.
pub mod matrix {
    use super::*;

    pub fn serialize<S: Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
        as_ref(m).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DMatrix<f64>, D::Error> {
        Dense::deserialize(d)?
            .into_matrix()
            .map_err(D::Error::custom)
    }
}

/// A list of matrices.
pub mod matrices {
    use super::*;

    pub fn serialize<S: Serializer>(ms: &[DMatrix<f64>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(ms.iter().map(as_ref))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<DMatrix<f64>>, D::Error> {
        Vec::<Dense>::deserialize(d)?
            .into_iter()
            .map(|m| m.into_matrix().map_err(D::Error::custom))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Holder {
        #[serde(with = "matrix")]
        one: DMatrix<f64>,
        #[serde(with = "matrices")]
        many: Vec<DMatrix<f64>>,
    }

    fn encode<T: Serialize>(t: &T) -> Vec<u8> {
        icada_formats::package::encode(t).unwrap().0
    }

    fn decode(bytes: &[u8]) -> Result<Holder, icada_formats::package::PackageError> {
        let path = std::path::Path::new("forged.icpkg");
        icada_formats::package::decode(path, bytes).map(|(h, _)| h)
    }

    #[test]
    fn matrices_round_trip_bit_for_bit() {
        let h = Holder {
            one: DMatrix::from_fn(3, 2, |r, c| (r as f64 + 0.1) / (c as f64 + 0.7)),
            many: vec![DMatrix::identity(2, 2), DMatrix::zeros(0, 4)],
        };
        assert_eq!(decode(&encode(&h)).unwrap(), h);
    }

    #[test]
    fn sizes_whose_product_overflows_are_refused() {
        // 2³² × 2³² wraps to 0 in 64 bits: nalgebra's reader would take it with no entries.
        let no_more = Vec::<(usize, usize, Vec<f64>)>::new();
        let forged = (1usize << 32, 1usize << 32, Vec::<f64>::new(), no_more);
        let err = decode(&encode(&forged)).unwrap_err().to_string();
        assert!(
            err.contains("4294967296 × 4294967296 matrix with 0 entries"),
            "{err}"
        );
    }

    #[test]
    fn a_wrong_entry_count_is_refused() {
        let no_more = Vec::<(usize, usize, Vec<f64>)>::new();
        let forged = (2usize, 3usize, vec![1.0; 5], no_more);
        let err = decode(&encode(&forged)).unwrap_err().to_string();
        assert!(err.contains("a 2 × 3 matrix with 5 entries"), "{err}");
    }
}
