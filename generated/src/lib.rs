//! Committed generated geometry of the bundled swimmers.
