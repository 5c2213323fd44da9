//! `cowcatcher calibrate`: fit the map's fusion constants on simulated
//! runs, cross-validated, and write them as a map-config file.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use scenario::map_constants::{KEYS, MapConstants};
use sweep::calibrate::{self, Fit, FitOptions, Fold};

/// `cowcatcher calibrate` arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The scenarios to fit on (their worlds' truth scores each run).
    #[arg(required = true, value_name = "SCENARIO")]
    pub scenarios: Vec<PathBuf>,
    /// Where to write the fitted constants (a map-config file that `run`,
    /// `replay`, `sweep` and `map` load with `--map-config`).
    #[arg(long, value_name = "MAPCONFIG.toml")]
    pub out: PathBuf,
    /// Cross-validation folds: each fold's scenarios held out of a fit on
    /// the rest and scored with it (0: none; at most one per scenario).
    #[arg(long, default_value_t = 0)]
    pub folds: usize,
    /// Rounds of the coordinate search.
    #[arg(long, default_value_t = 2)]
    pub rounds: usize,
    /// The constants to fit, comma-separated (default: hit_rise,
    /// pass_fall, pass_under_fall, occupied_threshold).
    #[arg(long, value_delimiter = ',', value_name = "KEY,...")]
    pub vary: Option<Vec<String>>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Also write the fit and the folds as JSON.
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
}

/// Runs `cowcatcher calibrate`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let scenarios = super::run::load_scenarios(&args.scenarios)?;
    let vary = match &args.vary {
        None => calibrate::FITTED.to_vec(),
        Some(names) => names
            .iter()
            .map(|n| {
                KEYS.iter()
                    .copied()
                    .find(|k| *k == n.trim())
                    .with_context(|| format!("--vary: `{n}` is not one of {}", KEYS.join(", ")))
            })
            .collect::<anyhow::Result<_>>()?,
    };
    let options = FitOptions {
        rounds: args.rounds,
        vary,
        jobs: args.jobs,
    };
    let names: Vec<String> = scenarios.iter().map(|s| s.name.clone()).collect();
    eprintln!(
        "fitting on {} scenarios ({} rounds): {}",
        names.len(),
        options.rounds,
        names.join(", ")
    );
    let fit = calibrate::fit(&scenarios, &options)?;
    print_fit(&fit);
    let folds = if args.folds > 0 {
        let folds = calibrate::cross_validate(&scenarios, args.folds, &options)?;
        print_folds(&folds);
        folds
    } else {
        Vec::new()
    };
    let header = format!(
        "The map's fusion constants, fitted by `cowcatcher calibrate` on\n{}:\ncost {:.3} with the defaults, {:.3} with these ({} sets tried).",
        names.join(", "),
        fit.start.cost,
        fit.best.cost,
        fit.evaluated
    );
    std::fs::write(&args.out, fit.best.constants.to_toml(&header))
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!("wrote {}", args.out.display());
    if let Some(path) = &args.json {
        let json = serde_json::json!({
            "scenarios": names,
            "defaults": evaluation_json(&fit.start),
            "fitted": evaluation_json(&fit.best),
            "evaluated": fit.evaluated,
            "folds": folds.iter().map(fold_json).collect::<Vec<_>>(),
        });
        std::fs::write(path, serde_json::to_string_pretty(&json)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn print_fit(fit: &Fit) {
    println!(
        "cost {:.3} with the defaults, {:.3} fitted ({} sets of constants tried)",
        fit.start.cost, fit.best.cost, fit.evaluated
    );
    for (key, (from, to)) in KEYS.iter().zip(
        fit.start
            .constants
            .values()
            .into_iter()
            .zip(fit.best.constants.values()),
    ) {
        println!("  {key:<20} {from:>8.4} → {to:.4}");
    }
}

fn print_folds(folds: &[Fold]) {
    println!(
        "cross-validation, {} folds (cost of the held-out runs):",
        folds.len()
    );
    println!("  {:<40} {:>10} {:>10}", "held out", "defaults", "fitted");
    for f in folds {
        println!(
            "  {:<40} {:>10.3} {:>10.3}",
            f.held_out.join(", "),
            f.held_out_default_cost,
            f.held_out_fitted_cost
        );
    }
}

fn constants_json(c: &MapConstants) -> serde_json::Value {
    KEYS.iter()
        .zip(c.values())
        .map(|(k, v)| ((*k).to_string(), serde_json::json!(v)))
        .collect::<serde_json::Map<_, _>>()
        .into()
}

fn evaluation_json(e: &calibrate::Evaluation) -> serde_json::Value {
    serde_json::json!({
        "constants": constants_json(&e.constants),
        "cost": e.cost,
        "costs": e.costs,
    })
}

fn fold_json(f: &Fold) -> serde_json::Value {
    serde_json::json!({
        "held_out": f.held_out,
        "fitted": evaluation_json(&f.fit.best),
        "held_out_default_cost": f.held_out_default_cost,
        "held_out_fitted_cost": f.held_out_fitted_cost,
    })
}
