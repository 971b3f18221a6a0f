//! The legacy strategies, kept behind the phases of the default search.
//!
//! * The **shot landscape** ([`landscape`], with [`node`], [`deviation`], [`reach`] and the
//!   geodesics' [`geodesic_scan`]): the landscape of the shot fixed-end problems, the default
//!   before the direct grid. It is public API (`Search::Landscape`, `--search landscape`, the
//!   benches and `landscape_two_basins.rs` compare it with the direct grid), and it is the
//!   first fallback of the direct search when none of its candidates polishes, within
//!   `RitzOptions::fallback_rhs_budget` (docs/solver.md §2 and "Layout").
//! * The **multistart** ([`multistart`], with its [`continuations`]): public API
//!   (`Search::Multistart`, `--search multistart`), and the last fallback of every search (in
//!   the solver's tests it finds two transitions of `landscape_time_penalty.rs` without short
//!   rows that neither the direct grid nor the shot landscape found).
//!
//! These files import only the shared leaves of `transition/` (set-up, tolerances, candidate,
//! landscape, attempts, the continuation loop) and each other; the spline and geodesic
//! drivers (`spline.rs`, `geodesic.rs`) hand their candidates to the same polish and finish as
//! the default search's.

pub(crate) mod continuations;
pub(crate) mod deviation;
pub(crate) mod geodesic_scan;
pub(crate) mod landscape;
pub(crate) mod multistart;
pub(crate) mod node;
pub(crate) mod reach;
