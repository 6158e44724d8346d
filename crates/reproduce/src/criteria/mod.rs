//! The criteria study (`--figures criteria`): EVOI-greedy against the query criteria of the
//! field (docs/CRITERIA.md) over [`ROUNDS`] rounds of simulated answers, on rock collection,
//! driving and three gymnasium environments, under a noiseless and two Boltzmann operators.
//!
//! Its work comes in units, each a domain's cell (k), operator and unit index: a drawn
//! instance of rock collection or driving, whose every candidate is the truth in turn, or one
//! candidate of a gymnasium file as the truth. A unit's sessions run through `evoi simulate`'s
//! study ([`evoi_study::simulate`]); its rows are the means over them, so the units are the
//! independent units of every interval. Resumable like the other figures: the raw CSV is
//! rewritten atomically as units finish, and a rerun of the same sources and seed runs only
//! the units (and methods) it lacks.

mod agreement;
mod plot;
mod rows;
mod summary;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, bail};
use evoi_methods::{Method, Settings};
use evoi_session::SessionSettings;
use evoi_study::SimulateOptions;
use indicatif::{ProgressBar, ProgressStyle};

pub use rows::{AGREEMENT, AgreementRow, RAW, UnitKey, UnitRow};
pub use summary::{CurveRow, Summary};

use crate::seeds::mix;
use crate::spec::Variant;

/// A domain of the study, as its CSVs name it. The discriminants enter the seeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Place {
    /// Rock collection as the paper's text describes it, n = 10; instance i has reward setting
    /// 1, 2, 3, 1, ... (i modulo 3).
    Rock = 0,
    /// Driving, n = 5.
    Driving = 1,
    /// `examples/domains/gymnasium/frozenlake-8x8.toml`.
    FrozenLake = 2,
    /// `examples/domains/gymnasium/cliffwalking.toml`.
    CliffWalking = 3,
    /// `examples/domains/gymnasium/taxi.toml`.
    Taxi = 4,
}

impl Place {
    /// Every domain, in the CSVs' order.
    pub const ALL: [Place; 5] =
        [Place::Rock, Place::Driving, Place::FrozenLake, Place::CliffWalking, Place::Taxi];

    /// Its name in the CSVs.
    pub fn name(self) -> &'static str {
        match self {
            Place::Rock => "rock",
            Place::Driving => "driving",
            Place::FrozenLake => "frozenlake-8x8",
            Place::CliffWalking => "cliffwalking",
            Place::Taxi => "taxi",
        }
    }

    /// The domain of a name.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The committed domain file of a gymnasium environment, under the repository root.
    fn file(self) -> Option<PathBuf> {
        match self {
            Place::Rock | Place::Driving => None,
            gym => Some(Path::new("examples/domains/gymnasium").join(format!("{}.toml", gym.name()))),
        }
    }

    /// What its units are: drawn `instance`s (every candidate the truth in turn), or the
    /// file's candidates as the `truth`.
    pub fn unit(self) -> &'static str {
        if self.file().is_some() { "truth" } else { "instance" }
    }
}

/// A cell of the study: a domain and the options per question.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    pub place: Place,
    pub k: usize,
}

/// The study's cells, in the CSVs' order.
pub const CELLS: [Cell; 7] = [
    Cell { place: Place::Rock, k: 2 },
    Cell { place: Place::Rock, k: 4 },
    Cell { place: Place::Driving, k: 2 },
    Cell { place: Place::Driving, k: 3 },
    Cell { place: Place::FrozenLake, k: 2 },
    Cell { place: Place::CliffWalking, k: 2 },
    Cell { place: Place::Taxi, k: 2 },
];

/// The simulated operator, and the robot's model of her (the same).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Operator {
    /// Picks her best option.
    Noiseless = 0,
    /// Boltzmann, beta = 1 per unit of plan value.
    Beta1 = 1,
    /// Boltzmann, beta = 5 per unit of plan value.
    Beta5 = 2,
}

impl Operator {
    /// Every operator, in the CSVs' order.
    pub const ALL: [Operator; 3] = [Operator::Noiseless, Operator::Beta1, Operator::Beta5];

    /// Its name in the CSVs.
    pub fn name(self) -> &'static str {
        match self {
            Operator::Noiseless => "noiseless",
            Operator::Beta1 => "beta=1",
            Operator::Beta5 => "beta=5",
        }
    }

    /// The operator of a name.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.name() == name)
    }

    /// Its Boltzmann rationality (`None`: noiseless).
    pub fn beta(self) -> Option<f64> {
        match self {
            Operator::Noiseless => None,
            Operator::Beta1 => Some(1.0),
            Operator::Beta5 => Some(5.0),
        }
    }
}

/// The methods compared, in legend order: EVOI-greedy first (every paired difference is
/// against it), the five criteria, and random questions.
pub const METHODS: [Method; 7] = [
    Method::Greedy,
    Method::InfoGain,
    Method::VolumeRemoval,
    Method::MaxRegret,
    Method::Thompson,
    Method::Idrl,
    Method::Random,
];

/// [`METHODS`] as the figure's variants (each with the default backend).
pub const VARIANTS: [Variant; 7] = [
    Variant::of(METHODS[0]),
    Variant::of(METHODS[1]),
    Variant::of(METHODS[2]),
    Variant::of(METHODS[3]),
    Variant::of(METHODS[4]),
    Variant::of(METHODS[5]),
    Variant::of(METHODS[6]),
];

/// The criteria whose questions are compared with EVOI-greedy's (module `agreement`).
pub const CRITERIA: [Method; 5] =
    [Method::InfoGain, Method::VolumeRemoval, Method::MaxRegret, Method::Thompson, Method::Idrl];

/// Answers per session.
pub const ROUNDS: usize = 8;
/// Instances of rock collection and of driving in a full run.
pub const FULL_INSTANCES: usize = 20;
/// Sessions per truth under a Boltzmann operator in a full run (the noiseless operator's
/// answers draw nothing: one session per truth).
const FULL_NOISY_SEEDS: usize = 2;
/// The candidates of each gymnasium file that are the truth in a quick run (all in a full run).
const QUICK_TRUTHS: usize = 3;

/// How much of the study a run computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Plan {
    /// Instances of rock collection and of driving.
    pub instances: usize,
    /// Sessions per truth under a Boltzmann operator.
    pub noisy_seeds: usize,
    /// The first this many candidates of a gymnasium file are the truth (`None`: all).
    pub gym_truths: Option<usize>,
}

impl Plan {
    /// A full run with `instances` instances, or the quick one CI runs.
    pub fn new(instances: usize, quick: bool) -> Self {
        Self {
            instances,
            noisy_seeds: if quick { 1 } else { FULL_NOISY_SEEDS },
            gym_truths: quick.then_some(QUICK_TRUTHS),
        }
    }
}

/// The instance seed of a rock or driving unit: the same instance under every k and operator.
fn instance_seed(base: u64, place: Place, index: usize) -> u64 {
    [place as u64, index as u64].into_iter().fold(mix(base ^ 0xc817e), |acc, v| mix(acc ^ v))
}

/// The first seed of a unit's sessions (its operator's and methods' draws).
fn session_seed(base: u64, key: &UnitKey) -> u64 {
    [key.cell.place as u64, key.cell.k as u64, key.operator as u64, key.index as u64]
        .into_iter()
        .fold(mix(base ^ 0x5e55), |acc, v| mix(acc ^ v))
}

/// Instance `index` of rock collection or driving.
fn instance(base: u64, place: Place, index: usize) -> anyhow::Result<evoi_domain::Domain> {
    use evoi_rock::{RewardSetting, RockConfig, RockProtocol};
    let seed = instance_seed(base, place, index);
    Ok(match place {
        Place::Rock => {
            let setting = RewardSetting::ALL[index % RewardSetting::ALL.len()];
            RockConfig::with_protocol(RockProtocol::Paper, 10, setting).domain(seed)?.0
        }
        Place::Driving => evoi_driving::DrivingConfig::default().domain(seed)?.0,
        gym => bail!("{} is a file, not drawn", gym.name()),
    })
}

/// The gymnasium files under `root`, loaded once (their candidates' optima are solved once
/// and shared by every unit).
fn load_files(root: &Path) -> anyhow::Result<BTreeMap<Place, evoi_domain::Domain>> {
    Place::ALL
        .into_iter()
        .filter_map(|place| Some((place, root.join(place.file()?))))
        .map(|(place, path)| {
            let d = evoi_domain_file::load(&path).with_context(|| format!("loading {}", path.display()))?;
            Ok((place, d))
        })
        .collect()
}

/// Every unit of the study under `plan`, in the CSVs' order, with the number of candidates
/// of each gymnasium file (read from the files).
fn units(plan: Plan, gym_candidates: &BTreeMap<Place, usize>) -> Vec<UnitKey> {
    let mut out = Vec::new();
    for cell in CELLS {
        let count = match gym_candidates.get(&cell.place) {
            Some(&n) => plan.gym_truths.map_or(n, |t| t.min(n)),
            None => plan.instances,
        };
        for operator in Operator::ALL {
            out.extend((0..count).map(|index| UnitKey { cell, operator, index }));
        }
    }
    out
}

/// Whether a unit also compares the criteria's questions with EVOI-greedy's: k = 2 under the
/// noiseless operator.
fn compares_questions(key: &UnitKey) -> bool {
    key.cell.k == 2 && key.operator == Operator::Noiseless
}

/// What the study produced.
#[derive(Debug)]
pub struct Produced {
    pub summary: Summary,
    pub agreement: Vec<AgreementRow>,
    pub written: Vec<PathBuf>,
}

/// Runs the study into `out` with `methods` (greedy among them), resuming the rows of
/// `resume`'s raw files when given, on `threads` threads; writes its CSVs and SVG.
pub fn produce(
    root: &Path,
    out: &Path,
    base: u64,
    plan: Plan,
    methods: &[Method],
    resume: bool,
    threads: usize,
) -> anyhow::Result<Produced> {
    if methods.first() != Some(&Method::Greedy) {
        bail!("the criteria study compares every method with greedy: greedy cannot be left out");
    }
    let files = load_files(root)?;
    let gym_candidates = files.iter().map(|(&p, d)| (p, d.model().num_candidates())).collect();
    let mut stored = if resume {
        rows::Stored::read(out)?
    } else {
        // Comparisons of an earlier run must not be resumed beside this run's manifest line.
        let earlier = out.join(AGREEMENT);
        if earlier.exists() {
            std::fs::remove_file(&earlier).with_context(|| format!("removing {}", earlier.display()))?;
        }
        rows::Stored::default()
    };
    let keys = units(plan, &gym_candidates);
    stored.retain(&keys);
    let seeds = |key: &UnitKey| if key.operator.beta().is_some() { plan.noisy_seeds } else { 1 };
    let todo: Vec<(UnitKey, Vec<Method>, bool)> = keys
        .iter()
        .filter_map(|key| {
            let missing: Vec<Method> =
                methods.iter().copied().filter(|&m| !stored.has(key, m, seeds(key))).collect();
            let compare = compares_questions(key) && !stored.has_agreement(key, methods);
            (!missing.is_empty() || compare).then_some((*key, missing, compare))
        })
        .collect();
    eprintln!(
        "reproduce-figures: criteria study: {} units to run ({} kept from an earlier run), {threads} threads",
        todo.len(),
        keys.len() - todo.len()
    );
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} units, {elapsed} elapsed, eta {eta}")?);
    let mut last_write = Instant::now();
    for (key, missing, compare) in todo {
        let drawn;
        let (domain, truths): (&evoi_domain::Domain, Vec<usize>) = match files.get(&key.cell.place) {
            Some(file) => (file, vec![key.index]),
            None => {
                drawn = instance(base, key.cell.place, key.index)?;
                (&drawn, (0..drawn.model().num_candidates()).collect())
            }
        };
        let seed = session_seed(base, &key);
        let context = || format!("criteria study, {key}");
        if !missing.is_empty() {
            let options = SimulateOptions {
                session: SessionSettings {
                    k: key.cell.k,
                    rounds: ROUNDS,
                    min_evoi: None,
                    options: Settings { beta: key.operator.beta(), ..Settings::default() },
                    ..SessionSettings::with_method(Method::Greedy)
                },
                methods: missing,
                seeds: seeds(&key),
                seed,
                truths: truths.clone(),
            };
            let sessions = evoi_study::simulate(domain, &options, threads, &|| ()).with_context(context)?;
            stored.add_sessions(&key, truths.len(), seeds(&key), &sessions);
        }
        if compare {
            let criteria: Vec<Method> = CRITERIA.into_iter().filter(|m| methods.contains(m)).collect();
            let found = agreement::agreement(domain, &key, &truths, seed, &criteria, threads)
                .with_context(context)?;
            stored.add_agreement(found);
        }
        bar.inc(1);
        // An interruption loses at most the last few seconds of work.
        if last_write.elapsed().as_secs() >= 5 {
            stored.write(out)?;
            last_write = Instant::now();
        }
    }
    bar.finish_and_clear();
    stored.write(out)?;
    let summary = summary::summarise(&stored, methods);
    let agreement = stored.agreement();
    summary::write(out, &summary)?;
    plot::plot(out, &summary)?;
    let written = [RAW, AGREEMENT, summary::SUMMARY, plot::SVG].iter().map(|f| out.join(f)).collect();
    Ok(Produced { summary, agreement, written })
}
