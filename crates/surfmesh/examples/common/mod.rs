//! Helpers shared by the benchmark examples (`mod common;` in each).

/// The value after the flag `name` in `args`, parsed; `default` when the flag is absent
/// or its value does not parse.
pub fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
