//! `inerter-lab`: the native command line over the library (SPEC "Command line").
//! Every subcommand takes `--json` and then prints exactly one JSON object on stdout.
//! Exit status: 0 success, 2 bad input (reason on stderr), 1 anything else.
#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    std::process::exit(cli::main());
}

#[cfg(target_arch = "wasm32")]
fn main() {}
