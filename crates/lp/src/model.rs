//! A linear (or mixed-integer linear) program as data: columns with costs, bounds and kinds, and
//! sparse rows, checked before a solver sees them.

use crate::LpError;

/// Optimisation direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// Maximise the objective.
    Maximise,
    /// Minimise the objective.
    Minimise,
}

/// The domain of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A real value within the bounds.
    Continuous,
    /// 0 or 1 (the bounds must lie within [0, 1]).
    Binary,
    /// An integer within the bounds.
    Integer,
}

/// A column of a [`LinearModel`], created by [`LinearModel::add_column`]. It is the column's
/// position: a row naming a position the model does not have is an error, but an id taken from
/// another model whose position exists here is not detected, so keep ids with their model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ColumnId(pub(crate) usize);

impl ColumnId {
    /// The column's position in the model and in [`crate::Outcome::primal`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// A row of one [`LinearModel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RowId(usize);

impl RowId {
    /// The row's position in the model.
    pub fn index(self) -> usize {
        self.0
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Column {
    pub(crate) kind: ColumnKind,
    pub(crate) cost: f64,
    pub(crate) lower: f64,
    pub(crate) upper: f64,
}

#[derive(Debug, Clone)]
pub(crate) struct RowSpec {
    pub(crate) lower: f64,
    pub(crate) upper: f64,
    pub(crate) start: usize,
}

/// A linear (or mixed-integer linear) program: columns with costs and bounds, sparse rows.
#[derive(Debug, Clone)]
pub struct LinearModel {
    pub(crate) sense: Sense,
    pub(crate) columns: Vec<Column>,
    pub(crate) rows: Vec<RowSpec>,
    pub(crate) entries: Vec<(usize, f64)>,
}

impl LinearModel {
    /// An empty model.
    pub fn new(sense: Sense) -> Self {
        Self { sense, columns: Vec::new(), rows: Vec::new(), entries: Vec::new() }
    }

    /// Adds a column with objective coefficient `cost` and bounds `lower..=upper`
    /// (either may be infinite). Checked when the model is solved.
    pub fn add_column(&mut self, kind: ColumnKind, cost: f64, lower: f64, upper: f64) -> ColumnId {
        self.columns.push(Column { kind, cost, lower, upper });
        ColumnId(self.columns.len() - 1)
    }

    /// Adds the row `lower <= sum coefficient * column <= upper`. Checked when the model is solved.
    pub fn add_row(&mut self, lower: f64, upper: f64, terms: &[(ColumnId, f64)]) -> RowId {
        let start = self.entries.len();
        self.entries.extend(terms.iter().map(|&(c, v)| (c.0, v)));
        self.rows.push(RowSpec { lower, upper, start });
        RowId(self.rows.len() - 1)
    }

    /// Changes the objective coefficient of a column.
    pub fn set_cost(&mut self, column: ColumnId, cost: f64) {
        if let Some(c) = self.columns.get_mut(column.0) {
            c.cost = cost;
        }
    }

    /// The optimisation direction.
    pub fn sense(&self) -> Sense {
        self.sense
    }

    /// Number of columns.
    pub fn num_columns(&self) -> usize {
        self.columns.len()
    }

    /// Number of rows.
    pub fn num_rows(&self) -> usize {
        self.rows.len()
    }

    /// Whether any column is binary or integer.
    pub fn is_mip(&self) -> bool {
        self.columns.iter().any(|c| c.kind != ColumnKind::Continuous)
    }

    pub(crate) fn row_terms(&self, row: usize) -> &[(usize, f64)] {
        let end = self.rows.get(row + 1).map_or(self.entries.len(), |r| r.start);
        &self.entries[self.rows[row].start..end]
    }

    /// Checks every number, bound and column reference.
    pub fn validate(&self) -> Result<(), LpError> {
        for (j, c) in self.columns.iter().enumerate() {
            check_finite(|| format!("cost of column {j}"), c.cost)?;
            check_bounds(|| format!("column {j}"), c.lower, c.upper)?;
            if c.kind == ColumnKind::Binary && (c.lower < 0.0 || c.upper > 1.0) {
                return Err(LpError::CrossedBounds {
                    what: format!("binary column {j} (bounds must lie within [0, 1])"),
                    lower: c.lower,
                    upper: c.upper,
                });
            }
        }
        for (i, r) in self.rows.iter().enumerate() {
            check_bounds(|| format!("row {i}"), r.lower, r.upper)?;
            for &(col, v) in self.row_terms(i) {
                if col >= self.columns.len() {
                    return Err(LpError::UnknownColumn { row: i, column: col, columns: self.columns.len() });
                }
                check_finite(|| format!("coefficient of column {col} in row {i}"), v)?;
            }
        }
        Ok(())
    }
}

fn check_finite(what: impl FnOnce() -> String, value: f64) -> Result<(), LpError> {
    if value.is_finite() { Ok(()) } else { Err(LpError::NotFinite { what: what(), value }) }
}

fn check_bounds(what: impl Fn() -> String, lower: f64, upper: f64) -> Result<(), LpError> {
    if lower.is_nan() || lower == f64::INFINITY {
        return Err(LpError::NotFinite { what: format!("lower bound of {}", what()), value: lower });
    }
    if upper.is_nan() || upper == f64::NEG_INFINITY {
        return Err(LpError::NotFinite { what: format!("upper bound of {}", what()), value: upper });
    }
    if lower > upper {
        return Err(LpError::CrossedBounds { what: what(), lower, upper });
    }
    Ok(())
}
