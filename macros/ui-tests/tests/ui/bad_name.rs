gaitspline_macros_ui::swimmer!("tests/ui/specs/bad_name.toml");

fn main() {}
