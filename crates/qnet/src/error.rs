use std::path::PathBuf;

/// Everything that can go wrong in the engine. Each message says what was wrong and with what,
/// so that the caller can fix the input without reading this crate.
#[derive(Debug, thiserror::Error)]
pub enum QnetError {
    #[error("invalid network description: {0}")]
    Spec(String),

    #[error("invalid argument: {0}")]
    Argument(String),

    #[error(
        "update step {step}: the {what} is not finite ({value}); the parameters were left as \
         they were before this step (check rewards and observations, or lower the learning rate)"
    )]
    NonFinite { step: u64, what: String, value: f32 },

    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },

    #[error("{}: not a valid safetensors file: {message}", path.display())]
    Format { path: PathBuf, message: String },

    #[error("{}: tensor `{name}` is missing (the file holds: {present})", path.display())]
    MissingTensor { path: PathBuf, name: String, present: String },

    #[error(
        "{}: tensor `{name}` has shape {found:?}, this network needs {expected:?} (was the file \
         saved for another network description or number of actions?)",
        path.display()
    )]
    TensorShape { path: PathBuf, name: String, expected: Vec<usize>, found: Vec<usize> },

    #[error("{}: tensor `{name}` has dtype {found}, only F32 is supported", path.display())]
    TensorDtype { path: PathBuf, name: String, found: String },

    #[error("{}: tensor `{name}` is not part of this network", path.display())]
    UnexpectedTensor { path: PathBuf, name: String },

    #[error("{}: {message}", path.display())]
    OptimizerState { path: PathBuf, message: String },

    #[error("{0}")]
    Kernels(String),
}
