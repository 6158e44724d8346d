//! Runs the methods of one (cell, trial) on its instance, through the method registry.

use std::time::Instant;

use anyhow::Context as _;
use evoi_driving::DrivingConfig;
use evoi_methods::{Runner, Settings};
use evoi_rock::{RockConfig, RockKindsConfig};

use super::spec::{DataPoint, Domain, FEATURES, Variant, method_seed};

/// What one method measured on one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub variant: Variant,
    pub evoi: f64,
    pub epu: f64,
    pub eus: Option<f64>,
    /// Wall-clock seconds of the method's run (choosing and scoring the query; the candidates'
    /// own optima are solved before the clock starts, once per instance, and shared).
    pub seconds: f64,
    /// `evoi / evoi_upper_bound` for methods with a bound: at least this fraction of the best
    /// achievable EVOI is certified.
    pub certified_fraction: Option<f64>,
}

/// The instance of a cell's trial.
fn instance(cell: &DataPoint, seed: u64) -> anyhow::Result<evoi_domain::Domain> {
    Ok(match cell.domain {
        Domain::Rock | Domain::RockAuthors => {
            let setting = cell.setting.context("rock cells have a setting")?;
            let protocol = cell.domain.rock_protocol().context("a rock domain has a protocol")?;
            RockConfig::with_protocol(protocol, cell.n, setting).domain(seed)?.0
        }
        Domain::Driving => DrivingConfig::default().domain(seed)?.0,
        Domain::RockKinds => {
            let grid = cell.grid.context("rock-kinds cells have a grid")?;
            RockKindsConfig::new(grid.width, grid.height, FEATURES, cell.n).domain(seed)?.0
        }
    })
}

/// Runs `variants` on the instance of `seed`, each with its own seed and its own runner, so
/// that no method's time includes work another did for it (the candidates' optima aside,
/// which are solved before any clock starts).
pub fn measure(cell: &DataPoint, seed: u64, variants: &[Variant]) -> anyhow::Result<Vec<Measurement>> {
    let domain = instance(cell, seed)?;
    let model = domain.model();
    model.candidate_optima()?;
    let prior = model.prior();
    variants
        .iter()
        .map(|&variant| {
            let start = Instant::now();
            let options = Settings { backend: variant.backend, ..Settings::default() }.validate()?;
            let runner = Runner::new(model, Some(domain.distance()), options);
            let r = runner
                .run(variant.method, prior, cell.k, method_seed(seed, cell, variant))
                .with_context(|| variant.name())?;
            let seconds = start.elapsed().as_secs_f64();
            let certified_fraction = r.certified_fraction();
            Ok(Measurement { variant, evoi: r.evoi, epu: r.epu, eus: r.eus, seconds, certified_fraction })
        })
        .collect()
}
