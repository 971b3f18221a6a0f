//! The computer algebra kernel.
