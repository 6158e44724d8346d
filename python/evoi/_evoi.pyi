"""Type stubs of the compiled module `evoi._evoi` (re-exported by `evoi`)."""

from os import PathLike
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "EvoiError",
    "InvalidInputError",
    "SolverError",
    "LimitError",
    "MAX_ARRAY_ELEMENTS",
    "METHODS",
    "UNAVAILABLE_METHODS",
    "Model",
    "QueryResult",
    "Score",
    "Session",
    "Study",
    "load_domain",
    "parse_domain",
    "rock",
    "driving",
    "posterior",
]

__version__: str

MAX_ARRAY_ELEMENTS: int
"""The most numbers an array given to the package may hold (2^28): a larger shape raises
LimitError before the array is converted or copied (a broadcast view costs numpy nothing, a
copy would not)."""

METHODS: List[str]
"""Every method this build runs, by the name with a fixed spelling, and sampling-N /
sampling-pool-N for N = 10 and 50. Any N from 1 to 100000 is accepted."""

UNAVAILABLE_METHODS: Dict[str, str]
"""The methods this build leaves out (greedy-milp, unless the package was built with the cargo
feature `milp`), each with how to get it."""

_ArrayLike = npt.ArrayLike
_FloatArray = npt.NDArray[np.float64]
_IntArray = npt.NDArray[np.int64]

class EvoiError(Exception):
    """Every error the evoi library raises."""

class InvalidInputError(EvoiError):
    """An argument, array, belief, model or file that is malformed or inconsistent."""

class SolverError(EvoiError):
    """A solver ended without the answer asked of it (HiGHS's status, an evaluation singular to
    working precision, or an iteration that did not converge)."""

class LimitError(EvoiError):
    """A size past a documented limit (states, candidates, transitions, trajectories)."""

@final
class Model:
    """A reward-uncertain MDP: states, actions, transitions, n candidate rewards and a prior.

    Args:
        transitions: a numpy array (S, A, S) of P(s' | s, a), or a list (or tuple) of A
            matrices, one per action: each a numpy array (S, S), a scipy.sparse matrix (S, S),
            or a tuple (rows, cols, probs) of 1-D arrays (row = state, col = successor; S is
            then read from rewards or features). A nested Python list is read as one matrix
            per action, never as (S, A, S). Rows of terminal states are not read; every other
            state needs a distribution for every action.
        rewards: (n, S) state rewards, collected on occupying a non-terminal state and on
            arriving at a terminal one (which has no actions), as domain files collect them;
            or (n, S, A) rewards of state-action pairs (zero on terminal states).
        features: instead of rewards, features (S, A, d) or (S, d) (per state, collected as
            state rewards are), with
        weights: (n, d), one weight vector per candidate (r_j = features @ w_j). Without
            `names`, repeated rows (posterior samples that repeat) become one candidate, in the
            order of their first row, with their prior probabilities summed, as a domain file's
            [samples] are: `samples_read` and `samples_note` then say how many rows were read
            and how many distinct candidates remain, `prior` is per row given, and a merged
            candidate is named "candidate i", i its first row. Named rows are kept as given.
        start: a start state (default 0) or a distribution (S,) over states.
        terminal: the terminal states, as indices or a boolean mask (S,).
        gamma: discounted with this factor in (0, 1] (default: episodic, undiscounted until a
            terminal state, which every policy must reach).
        horizon: finite horizon of H decisions instead; states are then unrolled, state (t, s)
            having index t * S + s, and policies are over the unrolled states.
        prior: (n,) probabilities summing to 1 (default uniform).
        names: the candidates' names (none empty, none repeated).
        actions: the actions' names (the moves, on a grid).
        grid: (width, height) when state s is the cell (s % width, s // width): trajectory
            queries then measure distances between states on the grid (Manhattan) rather than
            counting the steps at which two trajectories differ.
        name: the model's name.
    """

    def __new__(
        cls,
        transitions: Union[_ArrayLike, Sequence[Any]],
        rewards: Optional[_ArrayLike] = None,
        *,
        features: Optional[_ArrayLike] = None,
        weights: Optional[_ArrayLike] = None,
        start: Union[int, _ArrayLike, None] = None,
        terminal: Optional[_ArrayLike] = None,
        gamma: Optional[float] = None,
        horizon: Optional[int] = None,
        prior: Optional[_ArrayLike] = None,
        names: Optional[Sequence[str]] = None,
        actions: Optional[Sequence[str]] = None,
        grid: Optional[Tuple[int, int]] = None,
        name: Optional[str] = None,
    ) -> Model: ...
    @property
    def num_states(self) -> int: ...
    @property
    def num_actions(self) -> int: ...
    @property
    def num_candidates(self) -> int: ...
    @property
    def samples_read(self) -> Optional[int]:
        """Rows read before repeats were merged (a domain file's [samples], or weights given with
        repeated rows; None otherwise)."""
    @property
    def samples_note(self) -> Optional[str]:
        """How many samples were read and how many distinct candidates remain."""
    @property
    def prior(self) -> _FloatArray:
        """The prior belief, (n,)."""
    @property
    def candidate_names(self) -> List[str]: ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def grid(self) -> Optional[Tuple[int, int]]:
        """(width, height) of a grid world, else None."""
    @property
    def criterion(self) -> str:
        """"episodic", "discounted" or "finite-horizon"."""
    @property
    def gamma(self) -> float: ...
    @property
    def horizon(self) -> Optional[int]: ...
    @property
    def layout(self) -> Optional[Dict[str, Any]]:
        """Generated models: {"rocks", "bonus", "positive", "negative"} for rock collection (rock
        cells (x, y), each candidate's bonus rocks, values) or {"cars"} for driving."""
    def solve(self, belief: Optional[_ArrayLike] = None) -> Tuple[_IntArray, float]:
        """The optimal policy (S,) for the belief's mean reward (default: the prior), and its
        expected value."""
    def values(self, policy: _ArrayLike) -> _FloatArray:
        """The value of a policy (S,) under every candidate, (n,)."""
    def candidate_policy(self, r: int) -> _IntArray:
        """Candidate r's optimal policy, (S,)."""
    def query(
        self,
        method: str,
        k: int,
        belief: Optional[_ArrayLike] = None,
        *,
        beta: Optional[float] = None,
        about_equal: Union[float, Literal["off"], None] = None,
        seed: int = 0,
        length: Optional[int] = None,
        samples: Optional[int] = None,
        starts: Optional[str] = None,
        backend: Optional[str] = None,
        time_limit: Optional[float] = None,
        budget: Optional[float] = None,
        objective: Optional[str] = None,
    ) -> QueryResult:
        """Chooses a query asking for k options with a method of METHODS, under the belief
        (weights, normalised; default: the prior), as `evoi query` does: at most one option per
        candidate with weight (`fewer_note` says why a query has fewer), each policy once.
        Options left out take the library's defaults, as on the command line. beta: a
        Boltzmann operator of that rationality (default noiseless). about_equal: an "about
        equal" answer within this fraction of the largest difference options can have (of a
        candidate's range of plan values for plans, of the largest distance between two paths
        for paths; default "off"). seed: every random draw. length, samples and starts:
        trajectory methods' steps per trajectory (4), sampled queries per start state (20) and
        start states ("auto", "all", "reachable:H", "sample:N[:SEED]"). backend: greedy steps
        by "auto", "enumeration", "ascent" or "milp"; time_limit: seconds per MILP step;
        budget: auto runs the exact enumeration when it is predicted to take at most this many
        seconds (0.1) or no longer than the ascent, else the ascent (`backend` and
        `backend_reason` say which ran and why). objective: what greedy, greedy-qi, best-known,
        optimal and query-projection maximise when the operator errs (a beta): "noisy" (the
        default: the noiseless construction, then a local search on the EPU under the
        operator; `noiseless_built_epu` is the construction's EPU under her) or "noiseless"."""
    def score_policies(
        self,
        policies: _ArrayLike,
        belief: Optional[_ArrayLike] = None,
        *,
        beta: Optional[float] = None,
        about_equal: Union[float, Literal["off"], None] = None,
    ) -> Score:
        """The responses, values, EUS, EPU and EVOI of a policy query (k, S) you give, under the
        operator model of `query`."""
    def score_trajectories(
        self,
        start: int,
        trajectories: _ArrayLike,
        belief: Optional[_ArrayLike] = None,
        *,
        beta: Optional[float] = None,
        about_equal: Union[float, Literal["off"], None] = None,
    ) -> Score:
        """The responses, EPU and EVOI of a trajectory query: the start state and the states
        after it, (k, l), -1 after a trajectory's end ("about equal" in units of paths of l
        steps)."""
    def eus(self, policies: _ArrayLike, responses: _ArrayLike, belief: Optional[_ArrayLike] = None) -> float:
        """EUS (Eq. 2) of policies (k, S) answered according to responses (n, k) or (n, k + 1)."""
    def epu(self, responses: _ArrayLike, belief: Optional[_ArrayLike] = None) -> float:
        """EPU (Eq. 1) of any query, given as its response model (n, m)."""
    def evoi(self, responses: _ArrayLike, belief: Optional[_ArrayLike] = None) -> float:
        """EVOI = EPU - V*(belief) of any query, given as its response model (n, m)."""

@final
class QueryResult:
    """A chosen query and its exact scores."""

    method: str
    kind: str
    """"policy" or "trajectory"."""
    seed: int
    """The seed of the method's draws."""
    asked_for: int
    """Options asked for (the k given)."""
    fewer_note: Optional[str]
    """Why the query asks fewer options than asked for, in words."""
    operator: str
    """The operator model the numbers are for, in words."""
    beta: Optional[float]
    """That model's Boltzmann rationality (None: noiseless)."""
    about_equal_threshold: Optional[float]
    """Its "about equal" threshold in the options' own units (None: no such answer)."""
    policies: Optional[_IntArray]
    """Policy queries: (k, S) actions."""
    subsets: Optional[List[List[int]]]
    """Policy queries: the candidates whose mean reward each policy is optimal for."""
    values: Optional[_FloatArray]
    """Policy queries: each option's value under each candidate, (n, k)."""
    start: Optional[int]
    trajectories: Optional[_IntArray]
    """Trajectory queries: the states after the start, (k, l), -1 after an early end."""
    actions: Optional[_IntArray]
    responses: _FloatArray
    """P(answer j | candidate r), (n, k), or (n, k + 1) with "about equal" last."""
    eus: Optional[float]
    epu: float
    evoi: float
    value_without_asking: float
    epu_upper_bound: Optional[float]
    """optimal, greedy, greedy-milp and best-known: no policy query of at most k options has a
    higher EPU."""
    relative_gap: Optional[float]
    evoi_upper_bound: Optional[float]
    """epu_upper_bound - value_without_asking (at least evoi): no policy query of at most k
    options has a higher EVOI."""
    certified_fraction: Optional[float]
    """evoi / evoi_upper_bound in [0, 1]: at least this fraction of the best achievable EVOI (1
    when no query is worth asking); never above the true fraction."""
    criterion_value: Optional[float]
    """info-gain, volume-removal, max-regret, idrl and the -paths methods: the criterion's value of the query
    under the operator it was chosen for (information in nats)."""
    noiseless_built_epu: Optional[float]
    """greedy, greedy-qi, best-known, optimal and query-projection built for a noisy operator
    (objective "noisy"): the EPU under the operator of the construction's query (for
    query-projection, the projected paths), never above epu."""
    greedy_bound: Optional[float]
    backend: Optional[str]
    backend_reason: Optional[str]
    heuristic: Optional[float]
    statuses: List[str]
    projected: Optional[_IntArray]
    """Query projection: the greedy policy query (k, S) it projected."""
    round: Optional[int]
    """Session questions: the 1-based round."""
    num_options: int
    """Options asked (distinct; possibly fewer than k)."""

@final
class Score:
    """The exact scores of a query you give."""

    responses: _FloatArray
    values: Optional[_FloatArray]
    eus: Optional[float]
    epu: float
    evoi: float
    value_without_asking: float

@final
class Session:
    """An elicitation session: questions chosen for the current belief, answers, undo, and its
    transcript.

    The same session as `evoi elicit` and `evoi serve`, with the same rules and defaults: round
    r's question depends only on the belief, the settings and r, so an undone round asks its
    question again; a question has at most k options, fewer when fewer candidates have weight
    or fewer distinct options are worth asking, or, for a Boltzmann operator, asking more
    would lower the EPU under her (`fewer_note` says which);
    the session stops after `rounds` rounds, when the belief is certain, when the next
    question's EVOI is below `min_evoi`, or at `finish()`. Answers are 0-based here (1-based at
    the terminal and in the browser). A session is used from one thread at a time (another
    thread's call raises RuntimeError while one runs).
    """

    def __new__(
        cls,
        model: Model,
        k: Optional[int] = None,
        method: Optional[str] = None,
        belief: Optional[_ArrayLike] = None,
        *,
        beta: Optional[float] = None,
        about_equal: Union[float, Literal["off"], None] = None,
        seed: Optional[int] = None,
        length: Optional[int] = None,
        samples: Optional[int] = None,
        starts: Optional[str] = None,
        backend: Optional[str] = None,
        time_limit: Optional[float] = None,
        budget: Optional[float] = None,
        objective: Optional[str] = None,
        rounds: Optional[int] = None,
        min_evoi: Optional[float] = None,
        truth: Optional[int] = None,
        ranked_answers: bool = False,
    ) -> Session:
        """Options left out take the library's defaults of a session a person answers: k 2,
        query-projection on grid worlds and greedy otherwise, seed 0, 5 rounds, min_evoi 1e-9,
        "about equal" within 0.02 (about_equal="off" removes it). truth: a simulated operator
        holding that candidate's reward answers `answer_simulated()`; with ranked_answers=True
        she ranks every option of questions of 3 to 5 options (her answer is then a list)."""
    @staticmethod
    def resume(
        model: Model,
        path: Union[str, PathLike[str]],
        *,
        rounds: Optional[int] = None,
        min_evoi: Optional[float] = None,
    ) -> Session:
        """The session a transcript saved (by `save`, `evoi elicit --transcript` or the browser
        page), with its settings, continuing after its last round; rounds and min_evoi may
        change."""
    @staticmethod
    def from_json(
        model: Model,
        text: str,
        *,
        rounds: Optional[int] = None,
        min_evoi: Optional[float] = None,
    ) -> Session:
        """As `resume`, from a transcript's JSON text."""
    def question(self) -> Optional[QueryResult]:
        """The open question (chosen now if none is open); None when the session has stopped."""
    @property
    def stopped(self) -> Optional[str]:
        """Why the session stopped, in words; None while it goes on."""
    def answer(self, answer: Union[int, Sequence[int]]) -> Optional[_FloatArray]:
        """Answers the open question with option `answer` (0-based), "about equal" when it
        equals the number of options, or a ranking of every option (a list of indices, best
        first; questions of 3 to 5 options, read by the Plackett-Luce rule); returns the belief
        after it, or None when no candidate with weight gives that answer (it is then not
        counted, and the question stays open)."""
    def about_equal(self) -> Optional[_FloatArray]: ...
    def answer_simulated(self) -> Union[int, List[int]]:
        """The simulated operator (`truth`) answers the open question; returns her answer. It
        always counts."""
    def undo(self) -> bool:
        """Takes back `finish()` (the session asks again), or else the last answer (its question is
        open again); False when there is nothing to take back."""
    def finish(self) -> None:
        """Stops asking (undo takes it back)."""
    def simulated_answer(self, truth: int) -> Optional[Union[int, List[int]]]:
        """The answer a simulated operator holding candidate `truth`'s reward would give to the
        open question (drawn with the round's seed, as `evoi simulate` does), without
        answering."""
    def transcript(self) -> str:
        """The transcript so far as JSON (evoi-transcript/2)."""
    def save(self, path: Union[str, PathLike[str]], overwrite: bool = False) -> None:
        """Writes the transcript to `path` whole. An existing file is replaced only when it is
        this session's earlier transcript (or one without answered rounds); another session's
        answered rounds only with `overwrite=True`; a file that is not a transcript never."""
    @property
    def belief(self) -> _FloatArray: ...
    @property
    def rounds(self) -> List[Tuple[Union[int, List[int]], _FloatArray, _FloatArray]]:
        """(answer, belief before, belief after) of every answered round; a ranking's answer is
        its list of indices, best first."""
    @property
    def model(self) -> Model: ...
    def plan(self) -> Tuple[_IntArray, float]:
        """The optimal policy for the current belief and its expected value."""

def load_domain(path: Union[str, PathLike[str]]) -> Model:
    """Loads a domain file (TOML: a grid world or a tabular model; docs/DOMAIN-FORMAT.md)."""

def parse_domain(text: str, file: str = "<string>") -> Model:
    """Parses a domain file's text."""

def rock(
    candidates: int = 5,
    setting: int = 1,
    seed: int = 0,
    protocol: str = "paper",
    *,
    width: Optional[int] = None,
    height: Optional[int] = None,
    noise: Optional[float] = None,
    rocks: Optional[int] = None,
    positive: Optional[Sequence[float]] = None,
    negative: Optional[float] = None,
) -> Model:
    """The rock-collection domain (protocol "paper" or "authors"), reward setting 1, 2 or 3,
    drawn from `seed`. The keywords override the protocol's grid (5 x 30), noise (0.05), number
    of rocks (4n), the candidates' values of their own rocks (the setting's) and of the others'
    (-1)."""

def driving(
    seed: int = 0,
    lanes: int = 5,
    rows: int = 30,
    cars: int = 5,
    *,
    crash: Optional[float] = None,
    hit: Optional[float] = None,
    tailgate: Optional[float] = None,
    lane_bonus: Optional[float] = None,
) -> Model:
    """The driving domain, drawn from `seed`; the keywords override the paper's values (a crash
    -10, the nasty driver's hit +1, the dangerous driver's tailgating +1, the lane keepers'
    bonus +0.01)."""

def posterior(belief: _ArrayLike, responses: _ArrayLike, answer: int) -> Optional[_FloatArray]:
    """Bayes' rule (Eq. 4): the belief after answer `answer` (a column of responses (n, m)), or
    None when no candidate with weight gives it."""

@final
class Study:
    """A simulated-user study's results: the four files `evoi simulate --out DIR` writes, as
    text, byte for byte (made by `evoi.study`)."""

    rows: str
    """simulate.csv: one row per method, truth, seed and round (regret, belief on the truth)."""
    summary: str
    """simulate-summary.csv: mean regret per method and round with its 95% interval, and what
    the interval is over (the independent units and how many)."""
    paired: str
    """simulate-paired.csv: every two methods' paired regret difference per round, its interval
    and Wilcoxon signed-rank test."""
    svg: str
    """simulate.svg: regret against rounds."""
    sessions: int
    """The sessions run: methods x truths x seeds."""
    key: str
    """What the shards of this study share (evoi's version, the model's fingerprint and the
    options'); merging refuses a shard of another study."""
    def save(self, path: Union[str, PathLike[str]]) -> None:
        """Writes the four files into the folder `path`, replacing only files an earlier study
        wrote there."""

def _study(
    model: Model,
    k: int,
    methods: Optional[List[str]] = None,
    *,
    rounds: Optional[int] = None,
    seeds: Optional[int] = None,
    seed: Optional[int] = None,
    truths: Optional[List[int]] = None,
    beta: Optional[float] = None,
    about_equal: Union[float, Literal["off"], None] = None,
    length: Optional[int] = None,
    samples: Optional[int] = None,
    starts: Optional[str] = None,
    backend: Optional[str] = None,
    time_limit: Optional[float] = None,
    budget: Optional[float] = None,
    objective: Optional[str] = None,
    interval: Optional[str] = None,
    threads: Optional[int] = None,
    shard: Optional[Tuple[int, int]] = None,
    merge: Optional[List[str]] = None,
    check: bool = False,
    ranked_answers: bool = False,
) -> Any:
    """The engine of `evoi.study`: the study whole (a Study); with shard=(i, n), the text of
    shard i of n's file; with merge=[texts], the Study merged from every shard's text; with
    check=True, None once the options (and shard) are checked."""
