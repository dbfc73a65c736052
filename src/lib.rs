//! Umbrella package: owns the workspace examples and end-to-end tests.
