//! surfmesh
