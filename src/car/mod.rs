//! placeholder: filled by the car work
