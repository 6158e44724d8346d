//! What each grid cell shows in a text drawing: the letter of its named feature, else whether
//! the candidates reward or penalise it, with the legend of those marks.

use crate::Domain;

/// The mark of a cell that belongs to more than one named feature.
pub const SEVERAL_FEATURES: char = '%';

/// Letters a feature may take: `A`-`Z` but `S`, which marks the start.
const FEATURE_LETTERS: usize = 25;

/// The marks of a grid's cells and what they mean.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CellMarks {
    /// One mark per cell, row-major from the south-west corner (empty without a grid).
    pub marks: Vec<char>,
    /// What the marks may mean, one entry per mark (`"P pond"`), in the legend's order; a
    /// drawing lists those it shows.
    pub legend: Vec<String>,
}

impl Domain {
    /// Each named feature's letter, in the features' order: the first letter of its name
    /// (upper-cased) that no earlier feature took, else the first free one of `A`-`Z`, never
    /// `S`; `None` when there are more features than 25 letters.
    pub fn feature_letters(&self) -> Option<Vec<char>> {
        if self.features.len() > FEATURE_LETTERS {
            return None;
        }
        let mut taken = vec!['S'];
        for f in &self.features {
            let free = |c: &char| !taken.contains(c);
            let letter = f
                .name
                .chars()
                .filter(char::is_ascii_alphabetic)
                .map(|c| c.to_ascii_uppercase())
                .find(free)
                .or_else(|| ('A'..='Z').find(free))?;
            taken.push(letter);
        }
        Some(taken.split_off(1))
    }

    /// Per cell of a grid world, as a text drawing marks it: a cell of a named feature shows
    /// the feature's letter ([`Domain::feature_letters`]; [`SEVERAL_FEATURES`] on a cell of
    /// more than one), any other cell its [`Domain::value_marks`] mark; with more than 25
    /// features, every cell its value mark. Costs O(cells + feature cells) beyond
    /// [`Domain::value_marks`].
    pub fn cell_marks(&self) -> CellMarks {
        let mut marks = self.value_marks();
        let mut legend = Vec::new();
        let letters = self.feature_letters().unwrap_or_default();
        if !letters.is_empty() {
            let mut letter_of = vec![None; marks.len()];
            for (f, &letter) in self.features.iter().zip(&letters) {
                for &c in &f.cells {
                    letter_of[c] = match letter_of[c] {
                        None => Some(letter),
                        Some(l) if l == letter => Some(l),
                        Some(_) => Some(SEVERAL_FEATURES),
                    };
                }
            }
            for (m, l) in marks.iter_mut().zip(letter_of) {
                if let Some(l) = l {
                    *m = l;
                }
            }
            legend.extend(self.features.iter().zip(&letters).map(|(f, l)| format!("{l} {}", f.name)));
            legend.push(format!("{SEVERAL_FEATURES} a cell of more than one feature"));
        }
        legend.push("+ some candidate rewards the cell".to_string());
        legend.push("- candidates only penalise it".to_string());
        CellMarks { marks, legend }
    }

    /// Per cell of a grid world: `+` where some candidate's value is positive, `-` where some
    /// is negative and none positive, `.` elsewhere (empty without a grid). Costs O(cells + n
    /// nnz) time and O(cells) memory for candidates of either form.
    pub fn value_marks(&self) -> Vec<char> {
        let Some(cells) = self.cells() else { return Vec::new() };
        let (mut positive, mut negative) = (vec![false; cells], vec![false; cells]);
        let mut mark = |values: &mut dyn Iterator<Item = (usize, f64)>| {
            for (c, v) in values {
                positive[c] |= v > 0.0;
                negative[c] |= v < 0.0;
            }
        };
        if let Some((_, weights)) = self.model.rewards().linear_parts() {
            let mut value = vec![0.0; cells];
            let touched = || self.features.iter().flat_map(|f| f.cells.iter().copied());
            for w in weights {
                for (feature, &wf) in self.features.iter().zip(w) {
                    for &c in &feature.cells {
                        value[c] += wf;
                    }
                }
                mark(&mut touched().map(|c| (c, value[c])));
                touched().for_each(|c| value[c] = 0.0);
            }
        } else {
            for values in &self.cell_values {
                mark(&mut values.iter().copied().enumerate());
            }
        }
        (0..cells)
            .map(|c| {
                if positive[c] {
                    '+'
                } else if negative[c] {
                    '-'
                } else {
                    '.'
                }
            })
            .collect()
    }
}
