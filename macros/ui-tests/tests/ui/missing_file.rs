gaitspline_macros_ui::swimmer!("tests/ui/specs/does_not_exist.toml");

fn main() {}
