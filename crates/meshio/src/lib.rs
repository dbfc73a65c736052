//! meshio
