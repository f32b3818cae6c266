//! What the std prelude gives and a `#![no_std]` crate must import from `alloc`.

pub(crate) use alloc::format;
pub(crate) use alloc::string::{String, ToString};
pub(crate) use alloc::vec;
pub(crate) use alloc::vec::Vec;
