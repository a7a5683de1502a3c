//! The library's one error type.
//!
//! Two families, which the binary maps to exit codes (docs/outputs.md, exit status):
//! * bad input (file, TOML, schema, value, arguments): exit 2 — [`Error::is_bad_input`];
//! * failed work (a singularity, no convergence, a limit that cannot be met, a failed verification): exit 1.
//!
//! Every bad-input variant names the offending key in the dotted form of docs/scenario.md
//! (`arms.1.links.2.mass`), so a user can find it in the file.

use std::path::PathBuf;

use crate::trajectory::Status;

/// The kind of singularity met while planning (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SingularKind {
    /// An arm's attitude-fixed linear rows (row-scaled) lost rank: the arm is stretched or folded.
    Jacobian,
    /// The row-scaled C = [J_v; Ĩ_bm] lost rank while the arms' rows did not: no joint motion
    /// that moves the end-effectors as asked is reactionless.
    Dependent,
    /// W = J_ω N lost rank: ζ̇ no longer fixes the motion (the robot itself is regular).
    ZetaLaw,
}

impl SingularKind {
    /// The status written to `summary.csv`.
    pub fn status(self) -> Status {
        match self {
            SingularKind::Jacobian => Status::SingularJacobian,
            SingularKind::Dependent => Status::SingularDependent,
            SingularKind::ZetaLaw => Status::DegenerateZetaLaw,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file is not valid UTF-8 or not valid TOML / CSV syntax.
    #[error("{}: {message}", path.display())]
    Syntax { path: PathBuf, message: String },
    /// A scenario value (or a missing / unknown key) is invalid. Displays as `KEY MESSAGE`,
    /// e.g. `arms.1.links.2.mass must be > 0`.
    #[error("{key} {message}")]
    Invalid { key: String, message: String },
    /// A URDF robot description is invalid (`src/scenario/urdf.rs`). Displays as
    /// `FILE: ELEMENT MESSAGE`, e.g. `arm.urdf: joint 'slider' has type `prismatic`; …`.
    #[error("{}: {element} {message}", path.display())]
    Urdf { path: PathBuf, element: String, message: String },
    /// A command-line argument is malformed (e.g. a `--set` without `=`).
    #[error("{0}")]
    Argument(String),
    /// The planner met a singularity (docs/model.md §4) at time `t`.
    #[error("{} at t = {t:.4} s: {detail}", kind.status())]
    Singular { kind: SingularKind, t: f64, detail: String },
    /// Planning failed for another reason (no convergence, an impossible bound set, a
    /// numerical breakdown). `status` is the summary.csv status word.
    #[error("{status}: {message}")]
    Failed { status: String, message: String },
    /// Planner runs failed (`rpl plan` with several planners, or `--verify`); each entry names
    /// the planner and its reason, e.g. `nominal: singular_jacobian at t = 19.8400 s: …`.
    #[error("{}", .0.join("; "))]
    Runs(Vec<String>),
    /// An output file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid { key: key.into(), message: message.into() }
    }

    /// True for bad input (exit status 2); false for failed work (exit status 1).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Error::Read { .. }
                | Error::Syntax { .. }
                | Error::Invalid { .. }
                | Error::Urdf { .. }
                | Error::Argument(_)
        )
    }

    /// The process exit status docs/outputs.md assigns to this error.
    pub fn exit_code(&self) -> i32 {
        if self.is_bad_input() { 2 } else { 1 }
    }

    /// The status word of failed work (`singular_jacobian`, `differ`, `sweep_failed`, …), when
    /// there is one.
    pub fn status(&self) -> Option<&str> {
        match self {
            Error::Singular { kind, .. } => Some(kind.status().as_str()),
            Error::Failed { status, .. } => Some(status),
            _ => None,
        }
    }

    /// The summary.csv status of a planner run that failed with this error, when its word is
    /// one of [`Status`]'s.
    pub fn plan_status(&self) -> Option<Status> {
        match self {
            Error::Singular { kind, .. } => Some(kind.status()),
            Error::Failed { status, .. } => Status::parse(status),
            _ => None,
        }
    }

    /// [`Error::Failed`] with a summary.csv status.
    pub fn failed(status: Status, message: impl Into<String>) -> Self {
        Error::Failed { status: status.as_str().into(), message: message.into() }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_carries_its_summary_status() {
        let detail = "W lost rank".to_string();
        let e = Error::Singular { kind: SingularKind::ZetaLaw, t: 1.5, detail };
        assert_eq!(e.to_string(), "degenerate_zeta_law at t = 1.5000 s: W lost rank");
        assert_eq!(e.status(), Some("degenerate_zeta_law"));
        assert_eq!(e.plan_status(), Some(Status::DegenerateZetaLaw));
        assert_eq!(SingularKind::Jacobian.status(), Status::SingularJacobian);
        assert_eq!(SingularKind::Dependent.status(), Status::SingularDependent);
        let e = Error::failed(Status::Infeasible, "no ζ̇ meets the bounds");
        assert_eq!(e.to_string(), "infeasible: no ζ̇ meets the bounds");
        assert_eq!((e.status(), e.plan_status()), (Some("infeasible"), Some(Status::Infeasible)));
        assert_eq!(e.exit_code(), 1);
        // words of failed work that are not a plan's status
        let e = Error::Failed { status: "differ".into(), message: "2 values differ".into() };
        assert_eq!((e.status(), e.plan_status()), (Some("differ"), None));
        assert_eq!(Error::Argument("--jobs must be at least 1".into()).plan_status(), None);
    }
}
