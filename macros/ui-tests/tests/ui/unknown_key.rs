gaitspline_macros_ui::swimmer!("tests/ui/specs/unknown_key.toml");

fn main() {}
