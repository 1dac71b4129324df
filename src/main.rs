//! The `calsim` binary: parse the command line, run the command, map errors to
//! exit codes (0 ok, 1 stage/solver failure, 2 bad usage or input, 3 mismatch).

use clap::Parser;
use std::process::ExitCode;

/// Large blocks on transparent huge pages: the flow solvers' stencil sweeps miss the TLB
/// less and fault fewer pages (see `calsim::huge_pages`).
#[global_allocator]
static ALLOCATOR: calsim::huge_pages::HugePageAllocator = calsim::huge_pages::HugePageAllocator;

fn main() -> ExitCode {
    // Ctrl-C and SIGTERM stop the whole run and any solver's process group.
    calsim::engine::interrupt::install();
    let cli = calsim::cli::Cli::parse();
    let mut out = std::io::stdout().lock();
    let mut err = std::io::stderr();
    match calsim::cli::commands::execute(cli.command, &mut out, &mut err) {
        Ok(code) => ExitCode::from(code.clamp(0, 255) as u8),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code().clamp(0, 255) as u8)
        }
    }
}
