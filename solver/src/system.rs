//! What a system is, apart from its geometry: the one metadata type shared by the generated
//! registry of bundled swimmers, the run-time tape geometry of a spec file and the command line.
//!
//! [`SystemMeta`] has no shape dimension in its type, so a list of systems of different
//! dimensions can hold it; [`SystemInfo`](crate::geometry::SystemInfo) is the fixed-dimension
//! part that [`crate::Geometry::info`] returns, and [`SystemMeta::describes`] checks that the two
//! agree. Both, and [`BaseFrame`], are defined once in `gaitspline-vocab` (shared with the code
//! generator, whose spec parser produces them) and re-exported here.

pub use gaitspline_vocab::{BaseFrame, SystemMeta};
