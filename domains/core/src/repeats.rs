//! Repeated samples merged: one candidate per distinct weight vector, its probability the sum
//! of its rows', in the order of first appearance.

use std::collections::HashMap;
use std::collections::hash_map::Entry;

/// The distinct rows of `rows` (row-major, `cols` numbers each; 0.0 and -0.0 alike, otherwise
/// bit for bit): each distinct row's first index, in order, with the summed `mass` of its
/// rows. `Err(i)` at the first row `i` that would make more than `most` distinct rows, before
/// anything more is kept. `mass` has one number per row.
pub fn merge_repeated_rows(
    rows: &[f64],
    cols: usize,
    mass: &[f64],
    most: usize,
) -> Result<(Vec<usize>, Vec<f64>), usize> {
    let key = |i: usize| -> Vec<u64> {
        rows[i * cols..(i + 1) * cols].iter().map(|&x| if x == 0.0 { 0 } else { x.to_bits() }).collect()
    };
    let mut first: HashMap<Vec<u64>, usize> = HashMap::with_capacity(mass.len());
    let (mut kept, mut summed) = (Vec::new(), Vec::new());
    for (i, &m) in mass.iter().enumerate() {
        match first.entry(key(i)) {
            Entry::Occupied(e) => summed[*e.get()] += m,
            Entry::Vacant(e) => {
                if kept.len() == most {
                    return Err(i);
                }
                e.insert(kept.len());
                kept.push(i);
                summed.push(m);
            }
        }
    }
    Ok((kept, summed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeats_merge_in_order_with_their_mass_summed() {
        let rows = [1.0, 2.0, 0.0, 3.0, 1.0, 2.0, -0.0, 3.0, 5.0, 5.0];
        let (kept, mass) = merge_repeated_rows(&rows, 2, &[0.1, 0.2, 0.3, 0.15, 0.25], 5).unwrap();
        assert_eq!(kept, vec![0, 1, 4]);
        assert_eq!(mass, vec![0.1 + 0.3, 0.2 + 0.15, 0.25]);
        // A third distinct row is one too many for most = 2: refused at row 4.
        assert_eq!(merge_repeated_rows(&rows, 2, &[0.2; 5], 2), Err(4));
    }
}
