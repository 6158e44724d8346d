//! Runs the methods of one (cell, trial) on its instance, through the method registry.

use std::time::Instant;

use anyhow::Context as _;
use evoi_driving::DrivingConfig;
use evoi_methods::{MethodOptions, Runner};
use evoi_rock::RockConfig;

use super::spec::{DataPoint, Domain, Method, method_seed};

/// What one method measured on one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub method: Method,
    pub evoi: f64,
    pub epu: f64,
    pub eus: Option<f64>,
    /// Wall-clock seconds of the method's run (choosing and scoring the query; the candidates'
    /// own optima are solved before the clock starts, once per instance, and shared).
    pub seconds: f64,
}

fn instance(cell: &DataPoint, seed: u64) -> anyhow::Result<evoi_domain::Domain> {
    Ok(match cell.domain {
        Domain::Rock | Domain::RockAuthors => {
            let setting = cell.setting.context("rock cells have a setting")?;
            let protocol = cell.domain.rock_protocol().context("a rock domain has a protocol")?;
            RockConfig::with_protocol(protocol, cell.n, setting).domain(seed)?.0
        }
        Domain::Driving => DrivingConfig::default().domain(seed)?.0,
    })
}

/// Runs `methods` on the instance of `seed`, each with its own seed and its own runner, so that
/// no method's time includes work another did for it (the candidates' optima aside, which are
/// solved before any clock starts).
pub fn measure(cell: &DataPoint, seed: u64, methods: &[Method]) -> anyhow::Result<Vec<Measurement>> {
    let domain = instance(cell, seed)?;
    let model = domain.model();
    model.candidate_optima()?;
    let prior = model.prior();
    methods
        .iter()
        .map(|&method| {
            let start = Instant::now();
            let runner = Runner::new(model, Some(domain.distance()), MethodOptions::default());
            let r = runner.run(method, prior, cell.k, method_seed(seed, method))?;
            let seconds = start.elapsed().as_secs_f64();
            Ok(Measurement { method, evoi: r.evoi, epu: r.epu, eus: r.eus, seconds })
        })
        .collect()
}
