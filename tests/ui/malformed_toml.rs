gaitspline::swimmer!("tests/ui/specs/malformed_toml.toml");

fn main() {}
