gaitspline_macros_ui::swimmer!("tests/ui/specs/malformed_toml.toml");

fn main() {}
