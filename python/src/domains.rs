//! Models from domain files and from the two generators (rock collection, driving).

use std::path::PathBuf;

use evoi_driving::DrivingConfig;
use evoi_grid::Cell;
use evoi_rock::{RewardSetting, RockConfig, RockProtocol};
use pyo3::prelude::*;

use crate::error::{invalid, py_err};
use crate::model::{Layout, Model};

/// Loads a domain file (TOML: a grid world or a tabular model; docs/DOMAIN-FORMAT.md).
#[pyfunction]
pub(crate) fn load_domain(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
    let domain = py.detach(|| evoi_domain_file::load(&path)).map_err(py_err)?;
    Ok(Model::from_domain(domain, Layout::None))
}

/// Parses a domain file's text; `file` names it in messages.
#[pyfunction]
#[pyo3(signature = (text, file = "<string>"))]
pub(crate) fn parse_domain(py: Python<'_>, text: &str, file: &str) -> PyResult<Model> {
    let domain = py.detach(|| evoi_domain_file::load_str(text, file)).map_err(py_err)?;
    Ok(Model::from_domain(domain, Layout::None))
}

fn cells(cells: &[Cell]) -> Vec<(usize, usize)> {
    cells.iter().map(|c| (c.x, c.y)).collect()
}

/// The rock-collection domain of the paper (`protocol="paper"`) or of its authors' code
/// (`"authors"`): n candidates, reward setting 1, 2 or 3, drawn with ChaCha8 from `seed`. The
/// other arguments override the protocol's grid (5 x 30), noise (0.05), number of rocks (4n),
/// each candidate's value of its own rocks (the setting's) and of the others' (-1).
#[pyfunction]
#[pyo3(signature = (candidates = 5, setting = 1, seed = 0, protocol = "paper", *, width = None, height = None,
    noise = None, rocks = None, positive = None, negative = None))]
pub(crate) fn rock(
    py: Python<'_>,
    candidates: usize,
    setting: u8,
    seed: u64,
    protocol: &str,
    width: Option<usize>,
    height: Option<usize>,
    noise: Option<f64>,
    rocks: Option<usize>,
    positive: Option<Vec<f64>>,
    negative: Option<f64>,
) -> PyResult<Model> {
    let setting = RewardSetting::from_number(setting)
        .ok_or_else(|| invalid(format!("setting: {setting}, expected 1, 2 or 3")))?;
    let protocol = match protocol {
        "paper" => RockProtocol::Paper,
        "authors" => RockProtocol::Authors,
        other => return Err(invalid(format!("protocol: {other:?}, expected \"paper\" or \"authors\""))),
    };
    let mut config = RockConfig::with_protocol(protocol, candidates, setting);
    config.width = width.unwrap_or(config.width);
    config.height = height.unwrap_or(config.height);
    config.noise = noise.unwrap_or(config.noise);
    config.rocks = rocks.or(config.rocks);
    config.positive = positive.or(config.positive);
    config.negative = negative.unwrap_or(config.negative);
    let (domain, placed) = py.detach(|| config.domain(seed)).map_err(py_err)?;
    let layout = Layout::Rock {
        rocks: cells(&placed.rocks),
        bonus: placed.bonus,
        positive: placed.positive,
        negative: placed.negative,
    };
    Ok(Model::from_domain(domain, layout))
}

/// The driving domain (the paper's values by default), drawn with ChaCha8 from `seed`: the
/// road, the other cars, and the drivers' values (a crash, -10; the nasty driver's hit, +1;
/// the dangerous driver's tailgating, +1; the lane keepers' bonus per cell, +0.01).
#[pyfunction]
#[pyo3(signature = (seed = 0, lanes = 5, rows = 30, cars = 5, *, crash = None, hit = None, tailgate = None,
    lane_bonus = None))]
pub(crate) fn driving(
    py: Python<'_>,
    seed: u64,
    lanes: usize,
    rows: usize,
    cars: usize,
    crash: Option<f64>,
    hit: Option<f64>,
    tailgate: Option<f64>,
    lane_bonus: Option<f64>,
) -> PyResult<Model> {
    let paper = DrivingConfig::default();
    let config = DrivingConfig {
        lanes,
        rows,
        cars,
        crash: crash.unwrap_or(paper.crash),
        hit: hit.unwrap_or(paper.hit),
        tailgate: tailgate.unwrap_or(paper.tailgate),
        lane_bonus: lane_bonus.unwrap_or(paper.lane_bonus),
        ..paper
    };
    let (domain, cars) = py.detach(|| config.domain(seed)).map_err(py_err)?;
    Ok(Model::from_domain(domain, Layout::Driving { cars: cells(&cars) }))
}
