//! Rust errors as Python exceptions: `EvoiError`, and under it `InvalidInputError`,
//! `SolverError` and `LimitError`, each with the Rust message.

use evoi_domain::DomainError;
use evoi_domain_file::DomainFileError;
use evoi_driving::DrivingError;
use evoi_grid::GridError;
use evoi_lp::LpError;
use evoi_mdp::MdpError;
use evoi_methods::MethodError;
use evoi_policy_query::PolicyQueryError;
use evoi_query::QueryError;
use evoi_rock::RockError;
use evoi_session::SessionError;
use evoi_trajectory::TrajectoryError;
use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::PyException;

create_exception!(evoi, EvoiError, PyException, "Every error the evoi library raises.");
create_exception!(
    evoi,
    InvalidInputError,
    EvoiError,
    "An argument, array, belief, model or file that is malformed or inconsistent."
);
create_exception!(
    evoi,
    SolverError,
    EvoiError,
    "A solver ended without the answer asked of it (HiGHS's status, an evaluation singular to working precision, or an iteration that did not converge)."
);
create_exception!(
    evoi,
    LimitError,
    EvoiError,
    "A size past a documented limit (of states, candidates, transitions or trajectories)."
);

/// Which exception an error is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Input,
    Solver,
    Limit,
}

/// Errors of the library crates, classified by what went wrong.
pub(crate) trait Classify: std::fmt::Display {
    fn kind(&self) -> Kind;
}

impl Classify for LpError {
    fn kind(&self) -> Kind {
        match self {
            LpError::Solver { .. } => Kind::Solver,
            _ => Kind::Input,
        }
    }
}

impl Classify for MdpError {
    fn kind(&self) -> Kind {
        match self {
            MdpError::TooLarge { .. } | MdpError::TooLargeCyclic { .. } | MdpError::TrajectoryCap { .. } => {
                Kind::Limit
            }
            MdpError::NoConvergence { .. } | MdpError::NearlySingular => Kind::Solver,
            MdpError::Lp(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for QueryError {
    fn kind(&self) -> Kind {
        match self {
            QueryError::Mdp(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for PolicyQueryError {
    fn kind(&self) -> Kind {
        match self {
            PolicyQueryError::TooManyCandidates { .. } | PolicyQueryError::TooManySamples { .. } => {
                Kind::Limit
            }
            PolicyQueryError::Milp { .. } => Kind::Solver,
            PolicyQueryError::Query(e) => e.kind(),
            PolicyQueryError::Mdp(e) => e.kind(),
            PolicyQueryError::Lp(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for TrajectoryError {
    fn kind(&self) -> Kind {
        match self {
            TrajectoryError::PolicyQuery(e) => e.kind(),
            TrajectoryError::Query(e) => e.kind(),
            TrajectoryError::Mdp(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for MethodError {
    fn kind(&self) -> Kind {
        match self {
            MethodError::PolicyQuery(e) => e.kind(),
            MethodError::Trajectory(e) => e.kind(),
            MethodError::Query(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for SessionError {
    fn kind(&self) -> Kind {
        match self {
            SessionError::Method(e) => e.kind(),
            SessionError::Query(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for GridError {
    fn kind(&self) -> Kind {
        match self {
            GridError::TooLarge { .. } => Kind::Limit,
            GridError::Mdp(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for RockError {
    fn kind(&self) -> Kind {
        match self {
            RockError::Grid(e) => e.kind(),
            RockError::Domain(e) => e.kind(),
            RockError::Query(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for DrivingError {
    fn kind(&self) -> Kind {
        match self {
            DrivingError::Grid(e) => e.kind(),
            DrivingError::Domain(e) => e.kind(),
            DrivingError::Query(e) => e.kind(),
            _ => Kind::Input,
        }
    }
}

impl Classify for evoi_study::StudyError {
    fn kind(&self) -> Kind {
        match self {
            evoi_study::StudyError::Session { error, .. } | evoi_study::StudyError::Model(error) => {
                error.kind()
            }
            evoi_study::StudyError::TooLarge(_) => Kind::Limit,
            _ => Kind::Input,
        }
    }
}

impl Classify for DomainError {
    fn kind(&self) -> Kind {
        Kind::Input
    }
}

impl Classify for DomainFileError {
    fn kind(&self) -> Kind {
        Kind::Input
    }
}

/// The Python exception of an error.
pub(crate) fn to_py(e: &dyn Classify) -> PyErr {
    let message = e.to_string();
    match e.kind() {
        Kind::Input => InvalidInputError::new_err(message),
        Kind::Solver => SolverError::new_err(message),
        Kind::Limit => LimitError::new_err(message),
    }
}

/// `InvalidInputError(message)`, for the bindings' own checks.
pub(crate) fn invalid(message: impl Into<String>) -> PyErr {
    InvalidInputError::new_err(message.into())
}

/// `LimitError(message)`, for the bindings' own size checks.
pub(crate) fn limit(message: impl Into<String>) -> PyErr {
    LimitError::new_err(message.into())
}

/// `?` on a library result: `.map_err(py_err)`.
pub(crate) fn py_err<E: Classify>(e: E) -> PyErr {
    to_py(&e)
}
