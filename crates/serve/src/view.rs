//! What the browser page draws, as JSON: the domain (its grid's cells, named features, each
//! candidate's reward per cell, terminal cells and start) and a session's state (the open
//! question's options as cell paths or state sequences, the belief, the answers so far, and at
//! the end the plan the robot will follow).

use evoi_domain::Domain;
use evoi_mdp::StateId;
use evoi_methods::Asked;
use evoi_session::Question;
use serde::Serialize;

use evoi_domain::{likely_path, move_words, plan_notes, start_state};
use evoi_methods::{QueryKind, describe_operator};
use evoi_session::AnswerRecord;

/// Largest grid the page draws (cells); larger models are shown as state sequences.
pub const MAX_DRAWN_CELLS: usize = 10_000;

/// Most reward values (candidates times cells) sent to the page; past it, cells are shaded by
/// feature only.
pub const MAX_REWARD_VALUES: usize = 500_000;

/// Longest path sent to the page (states); a longer one is cut and says so.
pub const MAX_PATH_STATES: usize = 1_000;

/// A cell as `[x, y]`, x to the east and y to the north from the south-west corner.
type XY = [usize; 2];

/// The domain as the page draws it.
#[derive(Debug, Serialize)]
pub(crate) struct DomainView {
    /// The file's name.
    pub name: Option<String>,
    /// Candidate names.
    pub candidates: Vec<String>,
    /// The method choosing the questions.
    pub method: String,
    /// Options asked for per question.
    pub k: usize,
    /// At most this many rounds.
    pub rounds: usize,
    /// The grid, when there is one small enough to draw.
    pub grid: Option<GridView>,
    /// Why no grid is drawn.
    pub grid_note: Option<String>,
}

/// A grid world's drawing.
#[derive(Debug, Serialize)]
pub(crate) struct GridView {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The most likely start cell.
    pub start: Option<XY>,
    /// Cells where the episode ends.
    pub terminal: Vec<XY>,
    /// Named features and their cells.
    pub features: Vec<FeatureView>,
    /// `rewards[r][y * width + x]`: candidate r's reward on the cell as the file gives it
    /// (empty when the file does not give rewards cell by cell, or when they are more than
    /// [`MAX_REWARD_VALUES`] values).
    pub rewards: Vec<Vec<f64>>,
}

/// A named feature.
#[derive(Debug, Serialize)]
pub(crate) struct FeatureView {
    /// Its name.
    pub name: String,
    /// Its cells.
    pub cells: Vec<XY>,
}

/// A path drawn on the page: the states from the start, as the user numbered them, and their
/// cells on a drawn grid.
#[derive(Debug, Serialize)]
pub(crate) struct PathView {
    /// States, the start first.
    pub states: Vec<usize>,
    /// Their cells, when the grid is drawn.
    pub cells: Option<Vec<XY>>,
    /// Moves taken in words, slips named (`tries north but slips east`), for trajectory options.
    pub moves: Vec<String>,
    /// States left out past [`MAX_PATH_STATES`].
    pub cut: usize,
}

/// The open question.
#[derive(Debug, Serialize)]
pub(crate) struct QuestionView {
    /// 1-based round.
    pub round: usize,
    /// The method that chose it.
    pub method: String,
    /// The seed of its draws.
    pub seed: u64,
    /// `policy` or `trajectory`.
    pub kind: &'static str,
    /// The operator model its numbers are for, in words.
    pub operator: String,
    /// Options asked for.
    pub asked_for: usize,
    /// The question in plain words.
    pub text: &'static str,
    /// What the answer does.
    pub effect: &'static str,
    /// Why fewer options are shown than asked for.
    pub fewer_note: Option<String>,
    /// Notes on plans whose drawn paths coincide or repeat without an end.
    pub notes: Vec<String>,
    /// The question's numbers in plain words.
    pub worth: String,
    /// Expected value of the answer to the robot.
    pub evoi: f64,
    /// Expected utility of selection (plans).
    pub eus: Option<f64>,
    /// Expected value of its plan after the answer.
    pub epu: f64,
    /// Value of its plan without asking.
    pub value_without_asking: f64,
    /// Seconds spent choosing it.
    pub seconds: f64,
    /// Methods that build a greedy query: the backend its steps ran.
    pub backend: Option<&'static str>,
    /// Why that backend ran, in words.
    pub backend_reason: Option<String>,
    /// Whether "about equal" is an answer.
    pub about_equal: bool,
    /// Whether a ranking of every option, best first, is an answer (3 to 5 options).
    pub ranking: bool,
    /// The options.
    pub options: Vec<PathView>,
    /// `scores[r][j]`: candidate r's rating of option j, higher is better.
    pub scores: Vec<Vec<f64>>,
    /// `responses[r][i]`: the probability that an operator holding candidate r gives answer i
    /// (the options, then "about equal" when it is one).
    pub responses: Vec<Vec<f64>>,
}

/// One answered round.
#[derive(Debug, Serialize)]
pub(crate) struct AnsweredView {
    /// 1-based round.
    pub round: usize,
    /// The question's kind, `policy` or `trajectory`.
    pub kind: QueryKind,
    /// The answer.
    pub answer: AnswerRecord,
    /// The belief after it.
    pub posterior: Vec<f64>,
}

/// A belief in a few numbers ([`evoi_query::Belief::summary`]).
#[derive(Debug, Serialize)]
pub(crate) struct BeliefSummaryView {
    /// Candidates with positive probability.
    pub support: usize,
    /// 1 / sum of squared probabilities.
    pub effective_size: f64,
    /// In nats.
    pub entropy: f64,
}

impl BeliefSummaryView {
    /// The summary of `belief`.
    pub(crate) fn of(belief: &evoi_query::Belief) -> Self {
        let s = belief.summary(0);
        Self { support: s.support, effective_size: s.effective_size, entropy: s.entropy }
    }
}

/// The plan the robot follows at the end.
#[derive(Debug, Serialize)]
pub(crate) struct PlanView {
    /// Its most likely path.
    pub path: PathView,
    /// Why that path ends where it does, when it repeats without reaching a terminal state.
    pub note: Option<String>,
    /// Its value under each candidate.
    pub values: Vec<f64>,
}

/// A session's state.
#[derive(Debug, Serialize)]
pub(crate) struct StateView {
    /// The session's id.
    pub session: String,
    /// `asking` or `done`.
    pub status: &'static str,
    /// Why it stopped.
    pub stopped: Option<String>,
    /// A message about the last request (an answer that was not counted).
    pub notice: Option<String>,
    /// Rounds answered.
    pub answered: usize,
    /// At most this many rounds.
    pub max_rounds: usize,
    /// The current belief.
    pub belief: Vec<f64>,
    /// The belief in a few numbers: candidates with weight, effective sample size, entropy.
    pub belief_summary: BeliefSummaryView,
    /// Whether an answer can be taken back.
    pub can_undo: bool,
    /// The open question (while asking).
    pub question: Option<QuestionView>,
    /// The answers so far.
    pub history: Vec<AnsweredView>,
    /// The plan the robot will follow (when done).
    pub plan: Option<PlanView>,
}

/// The grid the page draws, if the domain has one of at most [`MAX_DRAWN_CELLS`] cells.
fn drawn_grid(domain: &Domain) -> Option<evoi_grid::Geometry> {
    domain.geometry().filter(|g| g.width.saturating_mul(g.height) <= MAX_DRAWN_CELLS)
}

impl DomainView {
    /// The domain's drawing.
    pub(crate) fn new(domain: &Domain, method: String, k: usize, rounds: usize) -> Self {
        let mdp = domain.model().mdp();
        let grid = drawn_grid(domain).map(|g| {
            let cells = g.width * g.height;
            let terminal = (0..cells.min(mdp.num_states()))
                .map(|s| StateId::new(s as u32))
                .filter(|&s| mdp.is_terminal(s))
                .map(|s| g.xy(s))
                .collect();
            let features = domain
                .features()
                .iter()
                .map(|f| FeatureView {
                    name: f.name.clone(),
                    cells: f.cells.iter().map(|&c| g.xy(StateId::new(c as u32))).collect(),
                })
                .collect();
            GridView {
                width: g.width,
                height: g.height,
                start: Some(g.xy(start_state(mdp))),
                terminal,
                features,
                rewards: if domain.model().num_candidates().saturating_mul(cells) <= MAX_REWARD_VALUES {
                    cell_rewards(domain, cells)
                } else {
                    Vec::new()
                },
            }
        });
        let grid_note = match (domain.geometry(), &grid) {
            (Some(g), None) => Some(format!(
                "The grid has {} cells, more than the {MAX_DRAWN_CELLS} this page draws, so paths are shown as state sequences.",
                g.width.saturating_mul(g.height)
            )),
            (None, _) => Some("This model has no grid, so plans are shown as the states they visit.".into()),
            _ => None,
        };
        Self {
            name: domain.name().map(str::to_string),
            candidates: domain.candidate_names().to_vec(),
            method,
            k,
            rounds,
            grid,
            grid_note,
        }
    }
}

/// Each candidate's reward per cell as the file gives it: its `cells` values, or for candidates
/// given by feature weights, the sum of the weights of the features holding the cell.
fn cell_rewards(domain: &Domain, cells: usize) -> Vec<Vec<f64>> {
    if !domain.cell_values().is_empty() {
        return domain.cell_values().iter().map(|v| v.iter().copied().take(cells).collect()).collect();
    }
    let Some((_, weights)) = domain.model().rewards().linear_parts() else { return Vec::new() };
    weights
        .iter()
        .map(|w| {
            let mut value = vec![0.0; cells];
            for (feature, &wf) in domain.features().iter().zip(w.iter()) {
                for &c in feature.cells.iter().filter(|&&c| c < cells) {
                    value[c] += wf;
                }
            }
            value
        })
        .collect()
}

/// A path of states (the start first) as the page draws it.
pub(crate) fn path_view(domain: &Domain, states: &[StateId], moves: Vec<String>) -> PathView {
    let kept = &states[..states.len().min(MAX_PATH_STATES)];
    PathView {
        states: kept.iter().map(|&s| domain.state_number(s)).collect(),
        cells: drawn_grid(domain).map(|g| kept.iter().map(|&s| g.xy(s)).collect()),
        moves: moves.into_iter().take(MAX_PATH_STATES).collect(),
        cut: states.len() - kept.len(),
    }
}

impl QuestionView {
    /// The drawing of `question`.
    pub(crate) fn new(domain: &Domain, question: &Question) -> Self {
        let mdp = domain.model().mdp();
        let r = &question.result;
        let (kind, options, notes) = match &r.asked {
            Asked::Policies { policies, .. } => {
                let paths: Vec<Vec<StateId>> = policies.iter().map(|p| likely_path(mdp, p)).collect();
                let options = paths.iter().map(|p| path_view(domain, p, Vec::new())).collect();
                ("policy", options, plan_notes(mdp, &paths))
            }
            Asked::Trajectories { query, .. } => {
                let options = query
                    .trajectories
                    .iter()
                    .map(|t| {
                        let states: Vec<StateId> = std::iter::once(query.start).chain(t.states()).collect();
                        path_view(domain, &states, move_words(domain, t))
                    })
                    .collect();
                ("trajectory", options, Vec::new())
            }
        };
        let responses = &r.responses;
        Self {
            round: question.round,
            method: r.method.name(),
            seed: r.seed,
            kind,
            operator: describe_operator(&r.operator, question.kind()),
            asked_for: r.asked_for,
            text: question.text(),
            effect: question.effect(),
            fewer_note: question.fewer_note(),
            notes,
            worth: question.worth(),
            evoi: r.evoi,
            eus: r.eus,
            epu: r.epu,
            value_without_asking: r.value_without_asking,
            seconds: question.seconds,
            backend: r.backend.as_ref().map(|c| c.backend.name()),
            backend_reason: r.backend.as_ref().map(|c| c.reason.clone()),
            about_equal: question.allows_no_preference(),
            ranking: question.allows_ranking(),
            options,
            scores: question.scores.clone(),
            responses: (0..responses.num_candidates()).map(|c| responses.row(c).to_vec()).collect(),
        }
    }
}
