//! Sweeps over one or two configuration keys and Monte Carlo draws (docs/sweep.md):
//! the `[sweep]` table and key paths ([`spec`]), the checked plan and the parallel
//! runs ([`run`]), the CSV and summary ([`output`]) and the PNG maps ([`maps`]).

pub mod maps;
pub mod output;
pub mod run;
pub mod spec;
