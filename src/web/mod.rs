//! Browser layer (wasm32 only): page, worker, plots.
