//! Elimination of the constant linear constraints C_p p = 0 at preprocessing (thesis
//! §2.3.1, §5.2.2): the coordinate partition and the velocity transformation p = B q + D p_x.
//!
//! Written here because it is the method's own step: a sparse Gauss–Jordan elimination
//! over the rows, one row at a time. Each row is first reduced by the pivots already chosen
//! (so it only holds non-pivot coordinates); a row whose free part then vanishes (relative
//! to its original size) is redundant and reported with its owner, and it must also hold
//! for the fixed coordinates (at the reference and for the prescribed changes), otherwise
//! the constraints are inconsistent. Otherwise a pivot is chosen among the row's free
//! coordinates with |a| ≥ ¼ max|a| (threshold pivoting, which keeps it rank revealing in
//! practice), preferring the coordinate with the lowest `priority` (element nodes before
//! reference nodes, later nodes before earlier ones), and its definition is substituted
//! into every earlier definition that uses it, so all definitions stay in terms of
//! independent and fixed coordinates only. Dependent coordinates are exactly the pivots;
//! rank(C_p) = number of pivots and dim q = dim p − rank − fixed.

use icada_solver::reduction::{Dependent, LinearRow, Reduction};
use std::collections::{BTreeMap, BTreeSet};

/// Result of [`eliminate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Elimination {
    pub reduction: Reduction,
    pub rank: usize,
    /// Indices (into the rows) of the redundant rows.
    pub redundant: Vec<usize>,
}

/// Rows that contradict each other for the fixed coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Inconsistent {
    /// The offending row (index into the rows).
    pub row: usize,
    /// Its residual after elimination (m or –).
    pub residual: f64,
    /// Rows whose combination it is.
    pub combination: Vec<usize>,
}

type Terms = Vec<(usize, f64)>;

const PIVOT_THRESHOLD: f64 = 0.25;
const DROP: f64 = 1e-14;
const REDUNDANT: f64 = 1e-9;

/// Eliminates `rows`. `fixed` marks clamped/prescribed coordinates (never pivots);
/// `reference` and `prescribed` are their values at the reference and their prescribed
/// change, for the consistency of redundant rows; `priority` orders pivot preference.
pub fn eliminate(
    rows: &[LinearRow],
    fixed: &[bool],
    reference: &[f64],
    prescribed: &[f64],
    priority: &[i64],
) -> Result<Elimination, Inconsistent> {
    // Pivot column → (definition: p_pivot = Σ c_j p_j, rows combined into it).
    let mut definitions: BTreeMap<usize, BTreeMap<usize, f64>> = BTreeMap::new();
    let mut sources: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
    // Column → pivots whose definition uses it.
    let mut users: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
    let mut redundant = Vec::new();
    for (ri, row) in rows.iter().enumerate() {
        let size = row
            .entries
            .iter()
            .fold(0.0_f64, |m, &(_, c)| m.max(c.abs()));
        if size == 0.0 {
            redundant.push(ri);
            continue;
        }
        let mut reduced: BTreeMap<usize, f64> = BTreeMap::new();
        let mut combined: BTreeSet<usize> = BTreeSet::new();
        combined.insert(ri);
        for &(col, c) in &row.entries {
            match definitions.get(&col) {
                Some(def) => {
                    for (&k, &d) in def {
                        *reduced.entry(k).or_insert(0.0) += c * d;
                    }
                    combined.extend(sources[&col].iter().copied());
                }
                None => *reduced.entry(col).or_insert(0.0) += c,
            }
        }
        reduced.retain(|_, v| v.abs() > DROP * size);
        let free_max = reduced
            .iter()
            .filter(|(k, _)| !fixed[**k])
            .fold(0.0_f64, |m, (_, v)| m.max(v.abs()));
        if free_max <= REDUNDANT * size {
            let on = |values: &[f64]| {
                let (sum, scale) = reduced
                    .iter()
                    .filter(|(k, _)| fixed[**k])
                    .fold((0.0, 0.0), |(s, a), (&k, &v)| {
                        (s + v * values[k], a + (v * values[k]).abs())
                    });
                (sum, scale)
            };
            let (r0, s0) = on(reference);
            let (r1, s1) = on(prescribed);
            let residual = r0.abs().max(r1.abs());
            if residual > 1e-9 * (s0 + s1).max(size) {
                return Err(Inconsistent {
                    row: ri,
                    residual,
                    combination: combined.into_iter().filter(|&r| r != ri).collect(),
                });
            }
            redundant.push(ri);
            continue;
        }
        let pivot = reduced
            .iter()
            .filter(|(k, v)| !fixed[**k] && v.abs() >= PIVOT_THRESHOLD * free_max)
            .min_by(|a, b| {
                priority[*a.0]
                    .cmp(&priority[*b.0])
                    .then(b.1.abs().total_cmp(&a.1.abs()))
                    .then(a.0.cmp(b.0))
            })
            .map(|(&k, _)| k)
            .expect("a free entry reaches the threshold");
        let a = reduced[&pivot];
        let definition: BTreeMap<usize, f64> = reduced
            .iter()
            .filter(|(&k, _)| k != pivot)
            .map(|(&k, &v)| (k, -v / a))
            .collect();
        // Substitute the new pivot into the definitions that use it.
        if let Some(using) = users.remove(&pivot) {
            for other in using {
                let def = definitions.get_mut(&other).expect("users are pivots");
                let c = def.remove(&pivot).unwrap_or(0.0);
                for (&k, &d) in &definition {
                    *def.entry(k).or_insert(0.0) += c * d;
                    users.entry(k).or_default().insert(other);
                }
                def.retain(|_, v| v.abs() > DROP);
                let extra: Vec<usize> = combined.iter().copied().collect();
                sources.get_mut(&other).expect("pivot").extend(extra);
            }
        }
        for &k in definition.keys() {
            users.entry(k).or_default().insert(pivot);
        }
        definitions.insert(pivot, definition);
        sources.insert(pivot, combined);
    }
    let dependents = definitions
        .iter()
        .map(|(&col, def)| {
            let entries = def.iter().map(|(&k, &v)| (k, v));
            let (fixed_part, independent): (Terms, Terms) = entries.partition(|(k, _)| fixed[*k]);
            Dependent {
                coordinate: col,
                independent,
                fixed: fixed_part,
            }
        })
        .collect();
    Ok(Elimination {
        rank: definitions.len(),
        reduction: Reduction { dependents },
        redundant,
    })
}

/// max |C_p B| over the rows: each row applied to the columns of B (round-off when exact).
pub fn max_cb(rows: &[LinearRow], reduction: &Reduction, fixed: &[bool]) -> f64 {
    let by_coordinate: BTreeMap<usize, &Dependent> = reduction
        .dependents
        .iter()
        .map(|d| (d.coordinate, d))
        .collect();
    let mut worst: f64 = 0.0;
    for row in rows {
        let mut acc: BTreeMap<usize, f64> = BTreeMap::new();
        for &(col, c) in &row.entries {
            match by_coordinate.get(&col) {
                Some(d) => {
                    for &(k, b) in &d.independent {
                        *acc.entry(k).or_insert(0.0) += c * b;
                    }
                }
                None if !fixed[col] => *acc.entry(col).or_insert(0.0) += c,
                None => {}
            }
        }
        worst = acc.values().fold(worst, |m, v| m.max(v.abs()));
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(owner: usize, entries: &[(usize, f64)]) -> LinearRow {
        LinearRow {
            owner,
            entries: entries.to_vec(),
        }
    }

    #[test]
    fn chain_is_eliminated_with_redundant_row_reported() {
        // p0 = p1, p1 = 2 p2, p0 = 2 p2 (redundant), 4 coordinates, none fixed.
        let rows = [
            row(0, &[(0, 1.0), (1, -1.0)]),
            row(1, &[(1, 1.0), (2, -2.0)]),
            row(2, &[(0, 1.0), (2, -2.0)]),
        ];
        let n = 4;
        let e = eliminate(&rows, &[false; 4], &[0.0; 4], &[0.0; 4], &[3, 2, 1, 0]).unwrap();
        assert_eq!(e.rank, 2);
        assert_eq!(e.redundant, vec![2]);
        assert!(max_cb(&rows, &e.reduction, &[false; 4]) < 1e-15);
        assert_eq!(e.rank + (n - e.rank), n);
        // Lowest priority pivots first: 1 and 2 depend on 0; 3 is untouched.
        let mut p = vec![3.0, 0.0, 0.0, 7.0];
        e.reduction.fill_dependents(&mut p);
        assert_eq!(p, vec![3.0, 3.0, 1.5, 7.0]);
    }

    #[test]
    fn conflicting_fixed_values_are_inconsistent() {
        // p0 = p1 = p2 with p0 fixed at 0 and p2 fixed at 1.
        let rows = [
            row(0, &[(0, 1.0), (1, -1.0)]),
            row(1, &[(1, 1.0), (2, -1.0)]),
        ];
        let fixed = [true, false, true];
        let err = eliminate(&rows, &fixed, &[0.0, 0.0, 1.0], &[0.0; 3], &[0, 0, 0]).unwrap_err();
        assert_eq!(err.row, 1);
        assert_eq!(err.combination, vec![0]);
        // Equal fixed values are merely redundant.
        let ok = eliminate(&rows, &fixed, &[1.0, 1.0, 1.0], &[0.0; 3], &[0, 0, 0]).unwrap();
        assert_eq!(ok.redundant, vec![1]);
    }
}
