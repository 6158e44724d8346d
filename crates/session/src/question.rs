//! One round's question: the chosen query, each option's score under each candidate, the
//! question in plain words, and the answers it accepts.

use evoi_methods::{Asked, MethodResult, QueryKind};
use evoi_query::{Belief, MAX_RANKED_OPTIONS, OperatorModel, Ranking, significant, weighted_index};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{Session, SessionError};

/// An answer to a question.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reply {
    /// Option j, 0-based.
    Option(usize),
    /// "About equal / no preference": the operator model's no-preference response.
    NoPreference,
    /// Every option in order, best first: read by the Plackett-Luce rule over the operator
    /// model ([`evoi_query::Ranking`]); questions of 3 to [`MAX_RANKED_OPTIONS`] options.
    Ranking(Ranking),
}

/// The fewest options a question must have for a ranking to be an answer: with two, a
/// ranking is a choice.
pub const MIN_RANKED_OPTIONS: usize = 3;

/// Whether a question of `options` options takes a ranking: [`MIN_RANKED_OPTIONS`] to
/// [`MAX_RANKED_OPTIONS`] of them.
pub fn takes_ranking(options: usize) -> bool {
    (MIN_RANKED_OPTIONS..=MAX_RANKED_OPTIONS).contains(&options)
}

/// A question of a session.
#[derive(Debug, Clone)]
pub struct Question {
    /// 1-based round number.
    pub round: usize,
    /// The belief it was chosen under.
    pub belief: Belief,
    /// The query and its exact scores, as the method registry returned them (a policy query
    /// asks each policy once).
    pub result: MethodResult,
    /// Wall-clock seconds spent choosing it.
    pub seconds: f64,
    /// `scores[r][j]`: how candidate r rates option j, higher is better: the policy's value
    /// V_r, or minus the expected distance of the trajectory from r's own.
    pub scores: Vec<Vec<f64>>,
    /// The operator model its answers are read under (the one its responses are for).
    pub operator: OperatorModel,
}

impl Question {
    pub(crate) fn new(
        session: &Session<'_>,
        round: usize,
        belief: Belief,
        result: MethodResult,
        seconds: f64,
    ) -> Result<Self, SessionError> {
        let model = session.domain().model();
        let scores = match &result.asked {
            Asked::Policies { policies, .. } => {
                let values = model.value_matrix(policies)?;
                (0..model.num_candidates()).map(|r| values.row(r).to_vec()).collect()
            }
            Asked::Trajectories { query, .. } => {
                let context = session.runner().trajectory_context(result.method)?;
                let marginals = context.marginals(query.start).map_err(evoi_methods::MethodError::from)?;
                context
                    .expected_distances(&marginals, &query.trajectories)
                    .into_iter()
                    .map(|row| row.into_iter().map(|d| 0.0 - d).collect())
                    .collect()
            }
        };
        let operator = session.runner().operator_model(result.method.kind())?;
        Ok(Self { round, belief, result, seconds, scores, operator })
    }

    /// Whether it asks about plans or short trajectories.
    pub fn kind(&self) -> QueryKind {
        match self.result.asked {
            Asked::Policies { .. } => QueryKind::Policy,
            Asked::Trajectories { .. } => QueryKind::Trajectory,
        }
    }

    /// Options shown.
    pub fn options(&self) -> usize {
        self.result.num_options()
    }

    /// Whether "about equal" is an answer (never with a single option, which no one can tie).
    pub fn allows_no_preference(&self) -> bool {
        self.options() >= 2 && self.result.responses.num_responses() > self.options()
    }

    /// Whether a ranking of its options is an answer: [`MIN_RANKED_OPTIONS`] to
    /// [`MAX_RANKED_OPTIONS`] options.
    pub fn allows_ranking(&self) -> bool {
        takes_ranking(self.options())
    }

    /// The reply that ranks the options in `order` (0-based option numbers, best first),
    /// checked: each option once, and a question that takes rankings.
    pub fn ranking_reply(&self, order: &[usize]) -> Result<Reply, SessionError> {
        let options = self.options();
        if !self.allows_ranking() {
            return Err(SessionError::RankingUnavailable { options });
        }
        Ranking::new(order, options).map(Reply::Ranking).map_err(|_| SessionError::NotARanking { options })
    }

    /// P(reply | r) for every candidate r: the question's response model for an option or
    /// "about equal", the Plackett-Luce product over its scores for a ranking.
    pub fn likelihoods(&self, reply: Reply) -> Result<Vec<f64>, SessionError> {
        let n = self.belief.len();
        if let Reply::Ranking(ranking) = reply {
            if !self.allows_ranking() {
                return Err(SessionError::RankingUnavailable { options: self.options() });
            }
            if ranking.len() != self.options() {
                return Err(SessionError::NotARanking { options: self.options() });
            }
            return (0..n)
                .map(|r| Ok(self.operator.ranking_likelihood(&self.scores[r], &ranking)?))
                .collect();
        }
        let j = self.response_index(reply)?;
        Ok((0..n).map(|r| self.result.responses.likelihood(r, j)).collect())
    }

    /// The answer of a simulated operator holding candidate `truth`'s reward, drawn from the
    /// question's response model with the round's own seed ([`crate::round_seed`]), so that
    /// it depends only on (seed, round, truth): a resumed session draws what an uninterrupted one
    /// would, and every method of a study meets the same draws. With `ranks`, on a question
    /// that takes a ranking, she orders every option instead, drawn over the k! orders (and
    /// "about equal") by the Plackett-Luce rule ([`evoi_query::OperatorModel::ranked_responses`]).
    /// `None` when the candidate could give no answer.
    pub fn simulated_reply(&self, truth: usize, seed: u64, ranks: bool) -> Option<Reply> {
        let mut rng = ChaCha8Rng::seed_from_u64(crate::round_seed(seed, self.round));
        let m = self.options();
        if ranks && self.allows_ranking() {
            let ranked = self.operator.ranked_responses(1, m, self.scores.get(truth)?).ok()?;
            let orders = Ranking::all(m).ok()?;
            return match weighted_index(ranked.row(0), &mut rng)? {
                i if i < orders.len() => Some(Reply::Ranking(orders[i])),
                _ => Some(Reply::NoPreference),
            };
        }
        match weighted_index(self.result.responses.row(truth), &mut rng)? {
            j if j < m => Some(Reply::Option(j)),
            _ => Some(Reply::NoPreference),
        }
    }

    /// The question in plain words.
    pub fn text(&self) -> &'static str {
        match self.kind() {
            QueryKind::Policy => "Which plan would you rather the robot follow?",
            QueryKind::Trajectory => "Which of these short paths is most like what you would do from here?",
        }
    }

    /// The question's numbers in plain words, four significant digits each: what it is worth to
    /// the robot (its EVOI), and what the robot's plan is worth now (the value without asking)
    /// and is expected to be worth after the answer (the EPU); for a question built for an
    /// operator who errs, also what the method's question before it was built for her would
    /// leave it worth (the result's `noiseless_built_epu`).
    pub fn worth(&self) -> String {
        let r = &self.result;
        let mut text = format!(
            "This question is worth {} to the robot: its plan is worth {} now and is expected to be worth {} after your answer.",
            significant(r.evoi),
            significant(r.value_without_asking),
            significant(r.epu)
        );
        match r.noiseless_built_epu {
            // The search kept the construction's query: its EPU, bit for bit.
            Some(start) if start == r.epu => text.push_str(
                " It is chosen knowing that answers are sometimes mistaken, and is the method's own question unchanged.",
            ),
            Some(start) => text.push_str(&format!(
                " It is chosen knowing that answers are sometimes mistaken: the method's own question, before that, is expected to leave the plan worth {}.",
                significant(start)
            )),
            None => {}
        }
        text
    }

    /// What an answer does, in one line.
    pub fn effect(&self) -> &'static str {
        match self.kind() {
            QueryKind::Policy => {
                "The robot will then plan for the candidate rewards that prefer the plan you pick."
            }
            QueryKind::Trajectory => {
                "The robot will then plan for the candidate rewards whose own paths are most like the one you pick."
            }
        }
    }

    /// Why fewer options are shown than were asked for, if they are.
    pub fn fewer_note(&self) -> Option<String> {
        self.result.fewer_note()
    }

    /// The response index of a reply, checked.
    pub(crate) fn response_index(&self, reply: Reply) -> Result<usize, SessionError> {
        let options = self.options();
        match reply {
            Reply::Option(j) if j < options => Ok(j),
            Reply::Option(j) => Err(SessionError::OutOfRange { given: j.saturating_add(1), options }),
            Reply::NoPreference if self.allows_no_preference() => Ok(options),
            Reply::NoPreference => Err(SessionError::NoPreferenceUnavailable),
            Reply::Ranking(_) => Err(SessionError::NotARanking { options }),
        }
    }
}
