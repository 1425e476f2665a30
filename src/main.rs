//! The `tracksim` command line. All work is done in `tracksim-cli`; this only hands over the exit code.

fn main() -> std::process::ExitCode {
    tracksim_cli::main()
}
