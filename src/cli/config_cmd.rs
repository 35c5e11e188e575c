//! `faultpid config`: print the built-in default as TOML, or check a file.

use super::args::load_config;
use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;

/// Comment printed above the default config.
const DEFAULT_HEADER: &str = "\
# faultpid configuration: the built-in default case (the paper's cylindrical robot, gains K0,
# no faults; SPEC §1–4). Every key is optional: leave out what you do not change.
# Matrices are lists of rows. Units: rad, m, s, kg, kg.m2, N, N.m.
# Faults are [[faults]] tables, e.g.
#   [[faults]]
#   kind = \"bias\"        # none | bias | drift | gain-drop | dropout | noise | table
#   channel = \"p1\"       # p1..p3 position sensor, v1..v3 velocity sensor, a1..a3 actuator
#   value = 0.01
#   onset = 0.5

";

/// Arguments of `faultpid config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Write the built-in default case (the paper's robot, K0, no faults) as TOML to stdout.
    #[arg(long)]
    print_default: bool,
    /// Parse and validate a config file; prints the effective config (defaults filled in).
    #[arg(long, value_name = "FILE")]
    check: Option<PathBuf>,
}

/// Run `faultpid config`.
pub fn run(args: ConfigArgs) -> Result<()> {
    match (args.print_default, args.check) {
        (true, None) => {
            print!(
                "{}{}",
                DEFAULT_HEADER,
                faultpid::config::Config::default().to_toml()
            );
            Ok(())
        }
        (false, Some(path)) => {
            let config = load_config(Some(&path))?;
            print!("{}", config.to_toml());
            Ok(())
        }
        _ => bail!("give exactly one of --print-default or --check FILE"),
    }
}
