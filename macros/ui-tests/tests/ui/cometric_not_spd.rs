gaitspline_macros_ui::swimmer!("tests/ui/specs/cometric_not_spd.toml");

fn main() {}
