//! placeholder: filled by the identify work
