//! The solver's integration tests, one module per concern, compiled as one test binary (one
//! link, one instantiation of the solver for each test geometry, instead of one per file).
//! `core_*`: the numerical core (gaits, jets, the ODE integrator, SE(2)); `shoot_*`: shooting,
//! transitions and their oracles; `ritz_*`, `landscape_*`: the direct method and the search.
//! The allocation count (`core_alloc.rs`) stays a binary of its own: it installs a counting
//! global allocator and runs without the harness. So does the seven-dimensional check
//! (`high_dim.rs`), behind the feature `high-dim-tests`: its one instantiation of the solver at
//! dimension 7 is a large part of a build, which `.ci/run` pays in a step of its own and the
//! README's test command does not.

#[path = "../support/reference_gaits.rs"]
mod reference_gaits;

mod constrained_flat;
mod core_gait;
mod core_gait_errors;
mod core_gait_fuzz;
mod core_jet;
mod core_ode;
mod core_se2;
mod flat_oracle;
mod landscape_parallel;
mod landscape_time_penalty;
mod landscape_two_basins;
mod limits_between_samples;
mod ritz_fixed_ends;
mod shoot_budget;
mod shoot_chunked;
mod shoot_errors;
mod shoot_flat;
mod shoot_inexact;
mod shoot_multiple;
mod shoot_paper;
mod shoot_reference;
mod shoot_scenario;
mod shoot_stationarity;
mod shoot_status;
mod shoot_touch_multiple;
mod shoot_transversality;
