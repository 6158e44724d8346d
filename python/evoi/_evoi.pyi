"""Type stubs of the compiled module `evoi._evoi` (re-exported by `evoi`)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "EvoiError",
    "InvalidInputError",
    "SolverError",
    "LimitError",
    "METHODS",
    "Model",
    "QueryResult",
    "Score",
    "Session",
    "load_domain",
    "parse_domain",
    "rock",
    "driving",
    "posterior",
]

__version__: str

METHODS: List[str]
"""Every method's name with a fixed spelling, and sampling-N / sampling-pool-N for N = 10 and 50.
Any N >= 1 is accepted."""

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
        rewards: (n, S) rewards of occupying a state, or (n, S, A) rewards of state-action pairs.
        features: instead of rewards, features (S, A, d) or (S, d), with
        weights: (n, d), one weight vector per candidate (r_j = features @ w_j).
        start: a start state (default 0) or a distribution (S,) over states.
        terminal: the terminal states, as indices or a boolean mask (S,).
        gamma: discounted with this factor in (0, 1] (default: episodic, undiscounted until a
            terminal state, which every policy must reach).
        horizon: finite horizon of H decisions instead; states are then unrolled, state (t, s)
            having index t * S + s, and policies are over the unrolled states.
        prior: (n,) probabilities summing to 1 (default uniform).
        names: the candidates' names.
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
        no_preference: Optional[float] = None,
        seed: int = 0,
        length: int = 4,
        samples: int = 20,
    ) -> QueryResult:
        """Chooses a query of at most k options with a method of METHODS, under the belief
        (default: the prior). beta: a Boltzmann operator of that rationality (default
        noiseless); no_preference: an "about equal" answer within this threshold (values for
        policies, distances for trajectories). seed: every random draw. length and samples:
        trajectory methods' steps per trajectory and sampled queries per start state."""
    def score_policies(
        self,
        policies: _ArrayLike,
        belief: Optional[_ArrayLike] = None,
        *,
        beta: Optional[float] = None,
        no_preference: Optional[float] = None,
    ) -> Score:
        """The responses, values, EUS, EPU and EVOI of a policy query (k, S) you give."""
    def score_trajectories(
        self,
        start: int,
        trajectories: _ArrayLike,
        belief: Optional[_ArrayLike] = None,
        *,
        beta: Optional[float] = None,
        no_preference: Optional[float] = None,
    ) -> Score:
        """The responses, EPU and EVOI of a trajectory query: the start state and the states
        after it, (k, l), -1 after a trajectory's end."""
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
    greedy_bound: Optional[float]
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
    """An elicitation session: questions chosen for the current belief, answers, undo.

    The same session as `evoi elicit` and `evoi serve`: round r's question depends only on the
    belief, the options and r, so an undone round asks its question again. A question has at
    most k options, fewer when fewer candidates have weight. A session is used from one thread
    at a time (another thread's call raises RuntimeError while one runs).
    """

    def __new__(
        cls,
        model: Model,
        k: int = 2,
        method: str = "greedy",
        belief: Optional[_ArrayLike] = None,
        *,
        beta: Optional[float] = None,
        no_preference: Optional[float] = None,
        seed: int = 0,
        length: int = 4,
        samples: int = 20,
    ) -> Session: ...
    def question(self) -> Optional[QueryResult]:
        """The open question (chosen now if none is open); None when at most one candidate has
        weight."""
    def answer(self, answer: int) -> _FloatArray:
        """Answers the open question with option `answer` (0-based), or "about equal" when it
        equals the number of options; returns the belief after it."""
    def about_equal(self) -> _FloatArray: ...
    def undo(self) -> bool:
        """Takes back the last answer; False when there was none."""
    def simulated_answer(self, truth: int) -> Optional[int]:
        """The answer of a simulated operator holding candidate `truth`'s reward to the open
        question (drawn with the round's seed, as `evoi simulate` does)."""
    @property
    def belief(self) -> _FloatArray: ...
    @property
    def rounds(self) -> List[Tuple[Optional[int], _FloatArray, _FloatArray]]:
        """(answer, belief before, belief after) of every answered round."""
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
