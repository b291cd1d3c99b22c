//! `cargo xtask report`: every shipped scenario (`scenarios/*.toml`) for
//! every controller, computed in memory and in parallel (rayon), written
//! by [`repro::scenarios::markdown`] to one `runs/all/report.md`.

use std::fs;
use std::path::{Path, PathBuf};

use plant_sim::{RunId, Scenario};
use rayon::prelude::*;
use repro::output::Staging;
use repro::scenarios::DIVERGENCE_BOUND;
use repro::sweep::Outcome;

use crate::sweep::outcome;

/// Options of `cargo xtask report`.
pub struct Options {
    /// Directory of the scenario files.
    pub scenarios: PathBuf,
    /// Output directory.
    pub out: PathBuf,
}

fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    // The paper first, then by name.
    files.sort_by_key(|p| (p.file_stem().is_none_or(|s| s != "paper"), p.clone()));
    Ok(files)
}

/// `cargo xtask report`.
pub fn main(opts: &Options) -> Result<(), String> {
    let files = scenario_files(&opts.scenarios)?;
    let scenarios = files
        .iter()
        .map(|p| Scenario::load(p).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    for sc in &scenarios {
        for id in RunId::ALL {
            sc.controller::<f64>(id).map_err(|e| e.to_string())?;
        }
    }
    let jobs: Vec<(usize, RunId)> = (0..scenarios.len())
        .flat_map(|i| RunId::ALL.into_iter().map(move |id| (i, id)))
        .collect();
    let start = std::time::Instant::now();
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|&(i, id)| outcome(&scenarios[i], id, DIVERGENCE_BOUND))
        .collect::<Result<_, _>>()?;
    let elapsed = start.elapsed().as_secs_f64();
    let per_scenario: Vec<&[Outcome]> = outcomes.chunks(RunId::ALL.len()).collect();

    let md = repro::scenarios::markdown(&scenarios, &files, &per_scenario);
    let staging = Staging::new(&opts.out)?;
    let path = staging.dir().join("report.md");
    fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    staging.commit()?;
    println!(
        "{} scenarios x {} controllers in {elapsed:.1} s; wrote {}",
        scenarios.len(),
        RunId::ALL.len(),
        opts.out.join("report.md").display()
    );
    Ok(())
}
