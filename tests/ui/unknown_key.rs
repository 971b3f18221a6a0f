gaitspline::swimmer!("tests/ui/specs/unknown_key.toml");

fn main() {}
