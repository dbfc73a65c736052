//! The `surfmesh` command line as a library: argument types, the meshing
//! pipeline (input checks, parameter resolution, the exact/solid choice), the
//! JSON reports, `check` and `batch`. The `surfmesh` binary parses a command line into
//! these types; the Python module builds them from keyword arguments, so both
//! front ends refuse the same inputs with the same messages and report the
//! same JSON keys.

pub mod args;
pub mod batch;
pub mod check;
pub mod error;
pub mod features;
pub mod mesh_cmd;
pub mod progress;
pub mod report;
pub mod surfaces;

pub use args::{
    AlgoArg, BatchArgs, CheckArgs, ImplicitArgs, InputMode, MeshOpts, RemeshArgs, RemeshOpts,
};
