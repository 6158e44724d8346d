"""Query selection for planning under reward uncertainty.

A robot unsure which of n candidate reward functions its operator holds may ask one
multiple-choice question; `evoi` chooses the question whose answer most improves its plan.

    >>> import evoi
    >>> model = evoi.rock(candidates=4, seed=7)
    >>> q = model.query("greedy", k=2)
    >>> q.subsets
    [[0, 1, 2, 3], [0]]
    >>> q.epu <= q.epu_upper_bound
    True
"""

from ._evoi import (
    MAX_ARRAY_ELEMENTS,
    METHODS,
    EvoiError,
    InvalidInputError,
    LimitError,
    Model,
    QueryResult,
    Score,
    Session,
    SolverError,
    Study,
    UNAVAILABLE_METHODS,
    __version__,
    driving,
    load_domain,
    parse_domain,
    posterior,
    rock,
)
from .gym import as_gymnasium_policy, from_gymnasium, from_seals
from .studies import study

__all__ = [
    "MAX_ARRAY_ELEMENTS",
    "METHODS",
    "EvoiError",
    "InvalidInputError",
    "LimitError",
    "Model",
    "QueryResult",
    "Score",
    "Session",
    "SolverError",
    "Study",
    "UNAVAILABLE_METHODS",
    "__version__",
    "as_gymnasium_policy",
    "driving",
    "from_gymnasium",
    "from_seals",
    "load_domain",
    "parse_domain",
    "posterior",
    "rock",
    "study",
]
