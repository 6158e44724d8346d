//! Runs the methods of one (cell, trial) on its instance.

use anyhow::Context as _;
use evoi_driving::DrivingConfig;
use evoi_grid::Geometry;
use evoi_policy_query::{GreedyBackend, GreedyOptions, greedy, optimal, query_iteration, sampling};
use evoi_query::{QuerySize, RewardUncertainMdp};
use evoi_rock::RockConfig;
use evoi_trajectory::{TrajectoryOptions, belief_change, disagreement, query_projection, random_query};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::spec::{Cell, Domain, Method, method_seed};

/// What one method measured on one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub method: Method,
    pub evoi: f64,
    pub epu: f64,
    pub eus: Option<f64>,
    pub seconds: f64,
}

fn instance(cell: &Cell, seed: u64) -> anyhow::Result<(RewardUncertainMdp, Geometry)> {
    Ok(match cell.domain {
        Domain::Rock => {
            let setting = cell.setting.context("rock cells have a setting")?;
            let inst = RockConfig::paper(cell.n, setting).generate(seed)?;
            (inst.model, inst.geometry)
        }
        Domain::Driving => {
            let inst = DrivingConfig::default().generate(seed)?;
            (inst.model, inst.geometry)
        }
    })
}

/// Runs `methods` on the instance of `seed`.
pub fn measure(cell: &Cell, seed: u64, methods: &[Method]) -> anyhow::Result<Vec<Measurement>> {
    let (model, geometry) = instance(cell, seed)?;
    let prior = model.prior().clone();
    let k = QuerySize::new(cell.k, cell.n)?;
    let mut out = Vec::with_capacity(methods.len());
    for &method in methods {
        let seed = method_seed(seed, method);
        let trajectory = TrajectoryOptions { seed, ..TrajectoryOptions::default() };
        let policy = |q: evoi_policy_query::PolicyQuery| Measurement {
            method,
            evoi: q.evoi,
            epu: q.epu,
            eus: Some(q.eus),
            seconds: q.seconds,
        };
        let traj = |r: evoi_trajectory::TrajectoryResult| Measurement {
            method,
            evoi: r.evoi,
            epu: r.epu,
            eus: None,
            seconds: r.seconds,
        };
        let m = match method {
            Method::Optimal => policy(optimal(&model, &prior, k)?.query),
            Method::Greedy => policy(greedy(&model, &prior, k, &GreedyOptions::default())?.query),
            Method::GreedyMilp => {
                let options = GreedyOptions { backend: GreedyBackend::Milp, ..GreedyOptions::default() };
                policy(greedy(&model, &prior, k, &options)?.query)
            }
            Method::GreedyQi => {
                let start = std::time::Instant::now();
                let g = greedy(&model, &prior, k, &GreedyOptions::default())?;
                policy(query_iteration(&model, &prior, &g.query, start)?)
            }
            Method::Sampling10 | Method::Sampling50 => {
                let samples = if method == Method::Sampling10 { 10 } else { 50 };
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                policy(sampling(&model, &prior, k, samples, &mut rng)?)
            }
            Method::QueryProjection => traj(query_projection(&model, &geometry, k, &trajectory)?),
            Method::BeliefChange => traj(belief_change(&model, &geometry, k, &trajectory)?),
            Method::Disagreement => traj(disagreement(&model, &geometry, k, &trajectory)?),
            Method::Random => traj(random_query(&model, &geometry, k, &trajectory)?),
        };
        out.push(m);
    }
    Ok(out)
}
