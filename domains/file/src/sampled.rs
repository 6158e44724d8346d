//! `[sampled]`: candidates drawn from a prior over feature weights (normal, uniform, fixed, or a
//! Dirichlet over a group of features), with a seeded ChaCha8 generator.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Gamma, Normal};
use serde::{Deserialize, Serialize};

use crate::validate::{MAX_REWARD, Validator};
use crate::{CandidateSection, DomainFile, DomainFileError};

/// The most candidates `[sampled]` may draw.
pub const MAX_SAMPLED: i64 = 1_000_000;

/// The most weights (candidates x features) `[sampled]` may draw: 2 x 10^7, such as 10^6
/// candidates of 20 features (about 2.8 GB and 13 s to load, while the drawn candidates are held
/// as named weights).
pub const MAX_SAMPLED_WEIGHTS: usize = 20_000_000;

/// `[sampled]`: `count` candidates whose weights are drawn, feature by feature, from `weights`
/// and `dirichlet`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampledSection {
    /// Number of candidates.
    pub count: i64,
    /// Seed of the draws.
    pub seed: u64,
    /// Candidate names are `"{name_prefix} {j}"` (default `sample`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name_prefix: Option<String>,
    /// One distribution per feature of `[features]` not in a Dirichlet group.
    #[serde(
        default,
        skip_serializing_if = "BTreeMap::is_empty",
        deserialize_with = "crate::schema::unique_keys"
    )]
    pub weights: BTreeMap<String, WeightDistribution>,
    /// Groups of features whose weights are drawn together from a Dirichlet.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dirichlet: Vec<DirichletGroup>,
}

/// A weight distribution: `distribution` is `normal` (`mean`, `sd`), `uniform` (`low`,
/// `high`) or `fixed` (`value`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightDistribution {
    /// `normal`, `uniform` or `fixed`.
    pub distribution: String,
    /// Mean of `normal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    /// Standard deviation of `normal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sd: Option<f64>,
    /// Lower end of `uniform`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low: Option<f64>,
    /// Upper end of `uniform`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high: Option<f64>,
    /// The value of `fixed`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
}

/// `[[sampled.dirichlet]]`: the weights of `features` are `scale` times a draw from a
/// Dirichlet with `concentration` (one per feature, or one for all).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirichletGroup {
    /// Feature names.
    pub features: Vec<String>,
    /// Concentrations, one per feature or a single one for all.
    pub concentration: Vec<f64>,
    /// A factor on the draw (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
}

/// A validated draw of one feature's weight.
enum Draw {
    Normal(Normal<f64>),
    Uniform { low: f64, high: f64 },
    Fixed(f64),
}

impl Validator<'_> {
    fn number(&self, field: &str, value: Option<f64>, expected: &str) -> Result<f64, DomainFileError> {
        match value {
            Some(v) if v.is_finite() && v.abs() <= MAX_REWARD => Ok(v),
            other => Err(self.field(field, other, expected)),
        }
    }

    fn distribution(&self, name: &str, w: &WeightDistribution) -> Result<Draw, DomainFileError> {
        let at = |f: &str| format!("sampled.weights.{name}.{f}");
        let unexpected = |f: &str, v: Option<f64>| -> Result<(), DomainFileError> {
            match v {
                Some(v) => Err(self.field(at(f), v, format!("no {f} for distribution {:?}", w.distribution))),
                None => Ok(()),
            }
        };
        let finite = "a finite number of magnitude at most 1e150";
        match w.distribution.as_str() {
            "normal" => {
                unexpected("low", w.low)?;
                unexpected("high", w.high)?;
                unexpected("value", w.value)?;
                let mean = self.number(&at("mean"), w.mean, finite)?;
                let sd = self.number(&at("sd"), w.sd, "a standard deviation >= 0")?;
                if sd < 0.0 {
                    return Err(self.field(at("sd"), sd, "a standard deviation >= 0"));
                }
                if mean.abs() + 40.0 * sd > MAX_REWARD {
                    return Err(self.field(at("sd"), sd, "mean and sd whose draws stay within 1e150"));
                }
                Normal::new(mean, sd).map(Draw::Normal).map_err(|e| self.field(at("sd"), sd, e.to_string()))
            }
            "uniform" => {
                unexpected("mean", w.mean)?;
                unexpected("sd", w.sd)?;
                unexpected("value", w.value)?;
                let low = self.number(&at("low"), w.low, finite)?;
                let high = self.number(&at("high"), w.high, finite)?;
                if low > high {
                    return Err(self.field(at("high"), high, format!("a number >= low ({low})")));
                }
                Ok(Draw::Uniform { low, high })
            }
            "fixed" => {
                unexpected("mean", w.mean)?;
                unexpected("sd", w.sd)?;
                unexpected("low", w.low)?;
                unexpected("high", w.high)?;
                Ok(Draw::Fixed(self.number(&at("value"), w.value, finite)?))
            }
            other => Err(self.field(
                format!("sampled.weights.{name}.distribution"),
                other,
                "\"normal\", \"uniform\" or \"fixed\"",
            )),
        }
    }

    /// The candidates `[sampled]` draws: candidate j's weights are drawn in order, the features
    /// of `weights` by name, then each Dirichlet group (gammas normalised), from one ChaCha8
    /// generator seeded with `seed`.
    pub(crate) fn draw(
        &self,
        d: &DomainFile,
        s: &SampledSection,
    ) -> Result<Vec<CandidateSection>, DomainFileError> {
        if !d.candidates.is_empty() {
            return Err(self.field("candidates", d.candidates.len(), "no [[candidates]] with [sampled]"));
        }
        let names = d.feature_names();
        if names.is_empty() {
            return Err(self.field(
                "sampled",
                "no features",
                "[sampled] with the features of a [grid]'s [features] or of [tabular.features]",
            ));
        }
        let count = self.size("sampled.count", s.count, MAX_SAMPLED)?;
        let weights = count.saturating_mul(names.len());
        if weights > MAX_SAMPLED_WEIGHTS {
            return Err(self.field(
                "sampled.count",
                count,
                format!(
                    "at most {MAX_SAMPLED_WEIGHTS} weights in all (count x features; {count} x {} = {weights}, about {} MB)",
                    names.len(),
                    weights / 10_000
                ),
            ));
        }
        let prefix = match &s.name_prefix {
            Some(p) if p.trim().is_empty() => {
                return Err(self.field("sampled.name_prefix", p, "a prefix that is not empty"));
            }
            Some(p) => p.clone(),
            None => "sample".to_string(),
        };
        // Each feature of [features] gets exactly one distribution.
        let mut owner: BTreeMap<&str, String> = BTreeMap::new();
        let mut claim = |name: &str, field: String| -> Result<(), DomainFileError> {
            let Some(&known) = names.iter().find(|n| **n == name) else {
                return Err(self.field(field, name, "the name of a feature of [features]"));
            };
            if let Some(before) = owner.insert(known, field.clone()) {
                return Err(self.field(
                    field,
                    name,
                    format!("a feature not given a distribution before (in {before})"),
                ));
            }
            Ok(())
        };
        let mut draws = Vec::new();
        for (name, w) in &s.weights {
            claim(name, format!("sampled.weights.{name}"))?;
            draws.push((name.clone(), self.distribution(name, w)?));
        }
        let mut groups = Vec::new();
        for (g, group) in s.dirichlet.iter().enumerate() {
            let at = |f: &str| format!("sampled.dirichlet[{g}].{f}");
            if group.features.is_empty() {
                return Err(self.field(at("features"), "[]", "at least one feature name"));
            }
            for (i, name) in group.features.iter().enumerate() {
                claim(name, at(&format!("features[{i}]")))?;
            }
            let m = group.features.len();
            let alphas: Vec<f64> = match group.concentration.len() {
                1 => vec![group.concentration[0]; m],
                len if len == m => group.concentration.clone(),
                len => {
                    return Err(self.field(at("concentration"), len, format!("1 or {m} concentrations")));
                }
            };
            let gammas = alphas
                .iter()
                .enumerate()
                .map(|(i, &a)| {
                    if a.is_finite() && a > 0.0 && a <= 1e6 {
                        Gamma::new(a, 1.0)
                            .map_err(|e| self.field(at(&format!("concentration[{i}]")), a, e.to_string()))
                    } else {
                        Err(self.field(at(&format!("concentration[{i}]")), a, "a concentration in (0, 1e6]"))
                    }
                })
                .collect::<Result<Vec<_>, _>>()?;
            let scale = self.number(&at("scale"), Some(group.scale.unwrap_or(1.0)), "a finite number")?;
            groups.push((group.features.clone(), gammas, scale));
        }
        if let Some(missing) = names.iter().find(|k| !owner.contains_key(*k)) {
            return Err(self.field(
                "sampled.weights",
                missing,
                format!("a distribution for every feature of [features] (none for {missing:?})"),
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
        let mut out = Vec::with_capacity(count);
        for j in 0..count {
            let mut weights = BTreeMap::new();
            for (name, draw) in &draws {
                let w = match draw {
                    Draw::Normal(n) => n.sample(&mut rng),
                    Draw::Uniform { low, high } => low + (high - low) * rand::RngExt::random::<f64>(&mut rng),
                    Draw::Fixed(v) => *v,
                };
                weights.insert(name.clone(), w);
            }
            for (names, gammas, scale) in &groups {
                let x: Vec<f64> = gammas.iter().map(|g| g.sample(&mut rng)).collect();
                let total: f64 = x.iter().sum();
                for (name, xi) in names.iter().zip(&x) {
                    // A total of 0 (every gamma underflowed) puts the mass uniformly.
                    let share = if total > 0.0 { xi / total } else { 1.0 / names.len() as f64 };
                    weights.insert(name.clone(), scale * share);
                }
            }
            out.push(CandidateSection {
                name: Some(format!("{prefix} {j}")),
                weights,
                ..CandidateSection::default()
            });
        }
        Ok(out)
    }
}

impl DomainFile {
    /// The same file with `[sampled]` replaced by the candidates it draws, as `[[candidates]]`
    /// with weights: loading either gives the same model. A file without `[sampled]` is
    /// returned as it is.
    pub fn with_drawn_candidates(&self, file: &str) -> Result<DomainFile, DomainFileError> {
        let Some(s) = &self.sampled else { return Ok(self.clone()) };
        let candidates = Validator { file }.draw(self, s)?;
        Ok(DomainFile { sampled: None, candidates, ..self.clone() })
    }
}
