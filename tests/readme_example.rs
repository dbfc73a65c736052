//! The README's library example is `examples/library_tour.rs` (which `cargo
//! test` compiles): the code block under "## The library" must be the body of
//! its `main`, line for line, so the README cannot drift from the API.

#[test]
fn readme_library_example_is_the_compiled_tour() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let tour = std::fs::read_to_string(format!("{root}/examples/library_tour.rs")).unwrap();
    let section = &readme[readme.find("## The library").expect("a library section")..];
    let start = section.find("```rust\n").expect("a rust block") + "```rust\n".len();
    let block = &section[start..start + section[start..].find("```").unwrap()];
    let body = tour
        .split_once("fn main() -> Result<(), Box<dyn Error>> {\n")
        .expect("the tour's main")
        .1;
    let mut body_lines = body.lines();
    for line in block.lines() {
        let expected = if line.trim().is_empty() {
            String::new()
        } else {
            format!("    {line}")
        };
        assert_eq!(
            body_lines.next(),
            Some(expected.as_str()),
            "README line {line:?}"
        );
    }
}
