//! The serde schema of domain files: what a file may say, before validation.

use std::collections::BTreeMap;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};

/// Exactly two integers `[x, y]` (a fixed-size array alone would ignore extra elements).
fn xy<'de, D: Deserializer<'de>>(d: D) -> Result<[i64; 2], D::Error> {
    let v = Vec::<i64>::deserialize(d)?;
    <[i64; 2]>::try_from(v.as_slice()).map_err(|_| D::Error::invalid_length(v.len(), &"an array of length 2"))
}

#[derive(Deserialize)]
struct Xy(#[serde(deserialize_with = "xy")] [i64; 2]);

fn xy_list<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[i64; 2]>, D::Error> {
    Ok(Vec::<Xy>::deserialize(d)?.into_iter().map(|c| c.0).collect())
}

/// A map whose keys are distinct: a key given twice is an error (TOML refuses it itself; JSON
/// would keep the last silently).
pub(crate) fn unique_keys<'de, D: Deserializer<'de>, V: Deserialize<'de>>(
    d: D,
) -> Result<BTreeMap<String, V>, D::Error> {
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Unique<V> {
        type Value = BTreeMap<String, V>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a map with distinct keys")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, mut access: A) -> Result<Self::Value, A::Error> {
            let mut map = BTreeMap::new();
            while let Some((key, value)) = access.next_entry::<String, V>()? {
                if map.contains_key(&key) {
                    return Err(A::Error::custom(format!("the key {key:?} is given twice")));
                }
                map.insert(key, value);
            }
            Ok(map)
        }
    }
    d.deserialize_map(Unique(std::marker::PhantomData))
}

fn xy_map<'de, D: Deserializer<'de>>(d: D) -> Result<BTreeMap<String, Vec<[i64; 2]>>, D::Error> {
    let map: BTreeMap<String, Vec<Xy>> = unique_keys(d)?;
    Ok(map.into_iter().map(|(k, v)| (k, v.into_iter().map(|c| c.0).collect())).collect())
}

/// A domain file: exactly one of `grid` or `tabular`, the candidates and an optional prior.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainFile {
    /// A name shown to users.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A grid world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<GridSection>,
    /// A general tabular model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tabular: Option<TabularSection>,
    /// Named sets of cells (grid worlds), for candidates given by feature weights.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty", deserialize_with = "xy_map")]
    pub features: BTreeMap<String, Vec<[i64; 2]>>,
    /// The reward candidates.
    #[serde(default)]
    pub candidates: Vec<CandidateSection>,
    /// Candidates drawn from a prior over feature weights, instead of `[[candidates]]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampled: Option<crate::SampledSection>,
    /// Candidates read from `.npy` arrays of posterior samples, instead of `[[candidates]]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<crate::SamplesSection>,
    /// Prior probabilities, one per candidate (default: uniform).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior: Option<Vec<f64>>,
}

/// How rewards accumulate: `episodic` (default), `discounted` with `discount`, or
/// `finite-horizon` with `horizon`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CriterionFields {
    /// `episodic`, `discounted` or `finite-horizon`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub criterion: Option<String>,
    /// The discount factor of `discounted`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub discount: Option<f64>,
    /// The number of decisions of `finite-horizon`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<i64>,
}

/// `[grid]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSection {
    /// Columns.
    pub width: i64,
    /// Rows.
    pub height: i64,
    /// Start cell `[x, y]`.
    #[serde(deserialize_with = "xy")]
    pub start: [i64; 2],
    /// Probability that the move is one of all moves uniformly at random.
    #[serde(default)]
    pub noise: f64,
    /// What a move off the grid does: `stay`, or the name of the move it becomes.
    #[serde(default = "default_off_grid")]
    pub off_grid: String,
    /// Rows whose cells are terminal.
    #[serde(default)]
    pub terminal_rows: Vec<i64>,
    /// Further terminal cells.
    #[serde(default, skip_serializing_if = "Vec::is_empty", deserialize_with = "xy_list")]
    pub terminal_cells: Vec<[i64; 2]>,
    /// The criterion.
    #[serde(flatten)]
    pub criterion: CriterionFields,
    /// The moves, in action order.
    pub moves: Vec<MoveSection>,
}

fn default_off_grid() -> String {
    "stay".to_string()
}

/// `[[grid.moves]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoveSection {
    /// Name.
    pub name: String,
    /// Offset `[dx, dy]`.
    #[serde(deserialize_with = "xy")]
    pub offset: [i64; 2],
}

/// `[tabular]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TabularSection {
    /// Number of states.
    pub states: i64,
    /// Number of actions.
    pub actions: i64,
    /// The start state (or use `start_distribution`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i64>,
    /// A start distribution.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub start_distribution: Vec<Outcome>,
    /// Terminal states.
    #[serde(default)]
    pub terminal: Vec<i64>,
    /// The criterion.
    #[serde(flatten)]
    pub criterion: CriterionFields,
    /// One entry per (state, action) of every non-terminal state.
    pub transitions: Vec<TransitionSection>,
    /// Named features of state-action pairs, for candidates given by feature weights (as a
    /// grid's `[features]` are): each entry a pair and its value, collected on taking the action.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty", deserialize_with = "unique_keys")]
    pub features: BTreeMap<String, Vec<PairValue>>,
}

/// A state and its probability.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outcome {
    /// State index.
    pub state: i64,
    /// Probability.
    pub p: f64,
}

/// `[[tabular.transitions]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransitionSection {
    /// From state.
    pub state: i64,
    /// Action.
    pub action: i64,
    /// Successors.
    pub to: Vec<Outcome>,
}

/// `[[candidates]]`: the reward is the sum of every part given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CandidateSection {
    /// Name shown to users.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Grid worlds: values of single cells, collected on occupying the cell.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cells: Vec<CellValue>,
    /// Grid worlds: a weight per feature of `[features]`, collected on each of its cells.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty", deserialize_with = "unique_keys")]
    pub weights: BTreeMap<String, f64>,
    /// Tabular models: one value per state, whatever the action.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub state_rewards: Vec<f64>,
    /// Tabular models: values of single state-action pairs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pairs: Vec<PairValue>,
}

/// A cell's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellValue {
    /// `[x, y]`.
    #[serde(deserialize_with = "xy")]
    pub at: [i64; 2],
    /// The reward.
    pub value: f64,
}

/// A state-action pair's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairValue {
    /// State index.
    pub state: i64,
    /// Action index.
    pub action: i64,
    /// The reward.
    pub value: f64,
}
