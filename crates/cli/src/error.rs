//! CLI errors: a message, an optional hint, and the exit code.

use std::fmt::Display;

/// Exit code: meshing or writing failed.
pub const EXIT_FAILURE: u8 = 1;
/// Exit code: bad input data or usage.
pub const EXIT_INPUT: u8 = 2;
/// Exit code: the mesher stopped early; the output was written, marked incomplete.
pub const EXIT_INCOMPLETE: u8 = 3;

/// An error the CLI reports as `error: ...` on one line of stderr.
#[derive(Debug)]
pub struct CliError {
    /// The process exit code.
    pub code: u8,
    /// What went wrong (its `{:#}` form, with context, is printed).
    pub error: anyhow::Error,
    /// What the user can do about it.
    pub hint: Option<String>,
}

impl CliError {
    /// A bad-input error (exit code 2).
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        CliError {
            code: EXIT_INPUT,
            error: error.into(),
            hint: None,
        }
    }

    /// A bad-input error from a message.
    pub fn input_msg(msg: impl Display) -> Self {
        Self::input(anyhow::anyhow!("{msg}"))
    }

    /// A failure (exit code 1).
    pub fn failure(error: impl Into<anyhow::Error>) -> Self {
        CliError {
            code: EXIT_FAILURE,
            error: error.into(),
            hint: None,
        }
    }

    /// Adds a hint.
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(hint.into());
        self
    }

    /// The one line printed on stderr.
    pub fn line(&self) -> String {
        let msg = format!("{:#}", self.error);
        let msg = msg.split_whitespace().collect::<Vec<_>>().join(" ");
        match &self.hint {
            Some(h) => format!("error: {msg} (hint: {h})"),
            None => format!("error: {msg}"),
        }
    }

    /// Prints [`CliError::line`] on stderr.
    pub fn print(&self) {
        eprintln!("{}", self.line());
    }
}

impl From<meshio::MeshIoError> for CliError {
    fn from(e: meshio::MeshIoError) -> Self {
        use meshio::MeshIoError as E;
        let hint = match &e {
            E::UnknownExtension { .. } => None,
            E::NotFound { .. } => Some("check the path".to_string()),
            E::Empty { .. } => Some("surfmesh needs a triangle mesh with faces".to_string()),
            E::Unsupported { .. } | E::Malformed { .. } | E::Truncated { .. } => Some(
                "re-export the file from your modelling tool, or convert it to OBJ".to_string(),
            ),
            _ => None,
        };
        let code = if e.is_input_problem() {
            EXIT_INPUT
        } else {
            EXIT_FAILURE
        };
        CliError {
            code,
            error: e.into(),
            hint,
        }
    }
}
