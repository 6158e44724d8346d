//! Runs the methods of one (cell, trial) on its instance, through the method registry.

use std::time::Instant;

use anyhow::Context as _;
use evoi_driving::DrivingConfig;
use evoi_grid::Geometry;
use evoi_methods::{MethodOptions, Runner};
use evoi_query::{QuerySize, RewardUncertainMdp};
use evoi_rock::RockConfig;

use super::spec::{Cell, Domain, Method, method_seed};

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

fn instance(cell: &Cell, seed: u64) -> anyhow::Result<(RewardUncertainMdp, Geometry)> {
    Ok(match cell.domain {
        Domain::Rock | Domain::RockAuthors => {
            let setting = cell.setting.context("rock cells have a setting")?;
            let protocol = cell.domain.rock_protocol().context("a rock domain has a protocol")?;
            let inst = RockConfig::with_protocol(protocol, cell.n, setting).generate(seed)?;
            (inst.model, inst.geometry)
        }
        Domain::Driving => {
            let inst = DrivingConfig::default().generate(seed)?;
            (inst.model, inst.geometry)
        }
    })
}

/// Runs `methods` on the instance of `seed`, each with its own seed and its own runner, so that
/// no method's time includes work another did for it (the candidates' optima aside, which are
/// solved before any clock starts).
pub fn measure(cell: &Cell, seed: u64, methods: &[Method]) -> anyhow::Result<Vec<Measurement>> {
    let (model, geometry) = instance(cell, seed)?;
    model.candidate_optima()?;
    let prior = model.prior();
    let k = QuerySize::new(cell.k, cell.n)?;
    methods
        .iter()
        .map(|&method| {
            let start = Instant::now();
            let runner = Runner::new(&model, Some(&geometry), MethodOptions::default());
            let r = runner.run(method, prior, k, method_seed(seed, method))?;
            let seconds = start.elapsed().as_secs_f64();
            Ok(Measurement { method, evoi: r.evoi, epu: r.epu, eus: r.eus, seconds })
        })
        .collect()
}
