//! The commands whose arguments and printing live in a file of their own.

pub mod lint;
