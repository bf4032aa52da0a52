//! placeholder: filled by the optimize work
