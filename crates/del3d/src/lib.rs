//! del3d
