gaitspline::swimmer!("tests/ui/specs/bad_name.toml");

fn main() {}
