//! The `brittle` command line (see `brittle --help`).

fn main() {
    std::process::exit(brittle::cli::main());
}
