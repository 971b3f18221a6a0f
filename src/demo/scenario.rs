//! Which systems and costs the demo solves for each link count.

use crate::cli::CostKind;

/// The scenario's problems for each link count: (fluid of the system, costs). The systems are
/// the bundled `<links>_link_<fluid>` ones.
pub const PROBLEMS: [(&str, &[CostKind]); 2] = [
    ("viscous", &[CostKind::Path]),
    ("perfect", &[CostKind::Acceleration, CostKind::Torque]),
];

/// The link counts the demo runs: three to six links on the bundled systems; with the feature
/// `large-systems` also seven to twelve, on the specs of `specs/large/` derived at run time
/// ([`crate::systems::MAX_DIM`]).
pub const LINKS: std::ops::RangeInclusive<usize> = 3..=crate::systems::MAX_DIM + 1;

/// The systems of the scenario for `links` links with their costs (None outside [`LINKS`]):
/// `<links>_link_<fluid>`, bundled or of `specs/large/`.
pub fn problems(links: usize) -> Option<Vec<(String, &'static [CostKind])>> {
    let word = match links {
        3 => "three",
        4 => "four",
        5 => "five",
        6 => "six",
        7 => "seven",
        8 => "eight",
        _ => return None,
    };
    Some(
        PROBLEMS
            .iter()
            .map(|(fluid, costs)| (format!("{word}_link_{fluid}"), *costs))
            .collect(),
    )
}
