//! The solver's integration tests, one module per concern, compiled as one test binary (one
//! link, one instantiation of the solver for each test geometry, instead of one per file).
//! `core_*`: the numerical core (gaits, jets, the ODE integrator, SE(2)); `shoot_*`: shooting,
//! transitions and their oracles; `ritz_*`, `landscape_*`: the direct method and the search.
//! The allocation count (`core_alloc.rs`) stays a binary of its own: it installs a counting
//! global allocator and runs without the harness.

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
mod high_dim_flat;
mod landscape_parallel;
mod landscape_time_penalty;
mod landscape_two_basins;
mod limits_between_samples;
mod ritz_fixed_ends;
mod shoot_budget;
mod shoot_chunked;
mod shoot_errors;
mod shoot_flat;
mod shoot_multiple;
mod shoot_paper;
mod shoot_reference;
mod shoot_scenario;
mod shoot_stationarity;
mod shoot_status;
mod shoot_transversality;
