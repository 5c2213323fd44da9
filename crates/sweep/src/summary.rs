//! `summary.md`: per scenario and speed, the mounts that detect every
//! target with the most warning, and the obstacles that hold the others back.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::axis::{format_value, short_value};
use crate::plan::{GridSpec, ScenarioEntry};
use crate::row::Row;
use crate::shard::Shard;

/// How many of the best mounts the summary lists per scenario and speed.
pub const BEST_LISTED: usize = 10;

/// The Markdown summary of a sweep's rows (all of them, or one shard's).
pub fn summary(grid: &GridSpec, shard: Shard, rows: &[Row]) -> String {
    let mut out = String::new();
    let speeds = grid
        .speed_mps
        .as_ref()
        .map_or_else(|| "each scenario's own".to_string(), |s| list(s));
    let _ = writeln!(out, "# Mount sweep\n");
    let _ = writeln!(
        out,
        "{} runs: {} scenario(s) × tilts {} ° × heights {} m × speeds {} m/s.",
        grid.points,
        grid.scenarios.len(),
        list(&grid.tilt_deg),
        list(&grid.height_m),
        speeds
    );
    if !shard.is_whole() {
        let _ = writeln!(
            out,
            "\nThis is shard {shard}: it holds {} of the {} runs. Merge the shards with \
             `cowcatcher sweep merge DIR... --out DIR` for the whole picture.",
            rows.len(),
            grid.points
        );
    }
    let _ = writeln!(
        out,
        "\nA scenario's *targets* are the obstacles it names in its expectations (except those it \
         declares unobservable), or all of them when it names none. A mount detects *in time* when \
         every target is detected at least the robot's stopping distance away (reaction plus \
         braking at the speed), and at least the scenario's own minimum warning. The CSV's columns \
         are defined in the `sweep` crate's documentation."
    );
    if grid.trials > 1 {
        let _ = writeln!(
            out,
            "\nEvery mount ran {} trials, each with its own draws of the scenario's errors{}{}. \
             Mounts are ranked by the share of trials that detected every target in time \
             (`p_all_detected`), then by the 5th percentile of the least warning over the trials \
             (a trial that missed a target counting 0), then by the 95th percentile of the \
             false-positive share.",
            grid.trials,
            if grid.tolerance.is_empty() {
                String::new()
            } else {
                format!(" (mount tolerance {})", grid.tolerance)
            },
            if grid.ideal { ", none (ideal)" } else { "" }
        );
    }
    for entry in &grid.scenarios {
        let own = vec![entry.speed_mps.clone()];
        for speed in grid.speed_mps.as_ref().unwrap_or(&own) {
            let group: Vec<&Row> = rows
                .iter()
                .filter(|r| r.scenario == entry.name && format_value(r.speed_mps) == *speed)
                .collect();
            section(&mut out, entry, speed, &group, grid.trials);
        }
    }
    out
}

fn section(out: &mut String, entry: &ScenarioEntry, speed: &str, rows: &[&Row], trials: u32) {
    let _ = writeln!(out, "\n## {} at {} m/s\n", entry.name, short_value(speed));
    let Some(first) = rows.first() else {
        let _ = writeln!(out, "No runs of this scenario and speed in this shard.");
        return;
    };
    let targets: Vec<String> = entry.targets.iter().map(|t| format!("`{t}`")).collect();
    let _ = writeln!(
        out,
        "Stopping distance {:.2} m. Targets: {}.\n",
        first.stopping_distance_m,
        if targets.is_empty() {
            "none".to_string()
        } else {
            targets.join(", ")
        }
    );
    let (collided, rows) = apart_collided(rows);
    if !collided.is_empty() {
        let _ = writeln!(
            out,
            "Not recommended, for their robot collided: {} ({}).\n",
            mounts(collided.len()),
            collided
                .iter()
                .map(|r| format!(
                    "{} ° at {} m, {} collisions",
                    short_value(&format_value(r.tilt_deg)),
                    short_value(&format_value(r.height_m)),
                    r.collisions
                ))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    let rows = &rows[..];
    if rows.is_empty() {
        let _ = writeln!(out, "Every mount's runs collided: none is recommended.");
        return;
    }
    if trials > 1 {
        ranked_by_trials(out, rows);
    } else {
        best_mounts(out, rows);
        limits(out, rows);
    }
}

/// The rows whose runs collided, and the others: a mount whose robot
/// collides is never recommended, however early it detects.
fn apart_collided<'a>(rows: &[&'a Row]) -> (Vec<&'a Row>, Vec<&'a Row>) {
    rows.iter().partition(|r| r.collisions > 0)
}

/// The mounts in the order that survives errors: the share of trials that
/// detected every target in time, then the low end of the warning, then
/// the high end of the false positives; each with what limits it.
fn ranked_by_trials(out: &mut String, rows: &[&Row]) {
    let mut ranked: Vec<&Row> = rows.to_vec();
    ranked.sort_by(|a, b| {
        let warning = |r: &Row| r.min_warning_p05_m.unwrap_or(f64::INFINITY);
        b.p_all_detected
            .total_cmp(&a.p_all_detected)
            .then(warning(b).total_cmp(&warning(a)))
            .then(
                a.false_positive_fraction_p95
                    .total_cmp(&b.false_positive_fraction_p95),
            )
            .then(a.canonical_cmp(b))
    });
    let _ = writeln!(
        out,
        "Mounts ranked over their trials ({} of {} listed):\n",
        ranked.len().min(BEST_LISTED),
        ranked.len()
    );
    mount_table(
        out,
        "| tilt (°) | height (m) | p(all in time) | warning p05 (m) | false positives p95 | phantom drop-off cells | what limits it |\n|---:|---:|---:|---:|---:|---:|---|",
        &ranked,
        |r| {
            format!(
                "{:.2} | {} | {:.2} % | {} | {}",
                r.p_all_detected,
                optional(r.min_warning_p05_m),
                100.0 * r.false_positive_fraction_p95,
                r.phantom_drop_off_cells,
                limit_of(r)
            )
        },
    );
    let _ = writeln!(out);
}

/// What keeps a mount from detecting every target in time in every trial:
/// the targets some trials failed, most often first.
fn limit_of(row: &Row) -> String {
    if row.failing_targets.is_empty() {
        return "nothing: every target in time in every trial".to_string();
    }
    let mut failing: Vec<&(String, u32)> = row.failing_targets.iter().collect();
    failing.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    failing
        .iter()
        .map(|(id, k)| format!("`{id}` not in time in {k} of {} trials", row.trials))
        .collect::<Vec<_>>()
        .join("; ")
}

fn best_mounts(out: &mut String, rows: &[&Row]) {
    let most = rows.iter().map(|r| r.targets_detected).max().unwrap_or(0);
    let mut best: Vec<&Row> = rows
        .iter()
        .copied()
        .filter(|r| r.targets_detected == most)
        .collect();
    let every = best.first().is_some_and(|r| r.detects_every_target());
    if every {
        let _ = writeln!(
            out,
            "Mounts that detect every target, most warning first ({} of {}):\n",
            best.len(),
            rows.len()
        );
    } else {
        let _ = writeln!(
            out,
            "No mount detects every target. The {} that detect the most ({most} of {}), most warning first:\n",
            mounts(best.len()),
            best.first().map_or(0, |r| r.targets)
        );
    }
    best.sort_by(|a, b| {
        let warning = |r: &Row| r.min_warning_distance_m.unwrap_or(f64::INFINITY);
        warning(b)
            .total_cmp(&warning(a))
            .then(a.false_positive_cells.cmp(&b.false_positive_cells))
            .then(a.canonical_cmp(b))
    });
    mount_table(
        out,
        "| tilt (°) | height (m) | least warning (m) | nearest target | in time | lookahead (m) | blind zone (m) | false-positive cells |\n|---:|---:|---:|---|---|---:|---:|---:|",
        &best,
        |r| {
            format!(
                "{} | {} | {} | {} | {} | {}",
                optional(r.min_warning_distance_m),
                r.nearest_target
                    .as_ref()
                    .map_or("–".to_string(), |t| format!("`{t}`")),
                if r.in_time { "yes" } else { "no" },
                optional(r.lookahead_m),
                optional(r.blind_zone_m),
                r.false_positive_cells
            )
        },
    );
    let mut nearest: BTreeMap<&str, usize> = BTreeMap::new();
    for r in &best {
        if let Some(t) = &r.nearest_target {
            *nearest.entry(t.as_str()).or_default() += 1;
        }
    }
    let sets: Vec<String> = nearest
        .iter()
        .map(|(t, n)| format!("`{t}` (at {n} of {} mounts)", best.len()))
        .collect();
    if !sets.is_empty() {
        let _ = writeln!(
            out,
            "\nThe targets that set the least warning among these: {}.",
            sets.join(", ")
        );
    }
    let _ = writeln!(out);
}

fn limits(out: &mut String, rows: &[&Row]) {
    let mut undetected: BTreeMap<&str, Vec<&Row>> = BTreeMap::new();
    let mut late: BTreeMap<&str, Vec<&Row>> = BTreeMap::new();
    for r in rows {
        for t in &r.undetected_targets {
            undetected.entry(t.as_str()).or_default().push(r);
        }
        for t in &r.late_targets {
            late.entry(t.as_str()).or_default().push(r);
        }
    }
    if undetected.is_empty() && late.is_empty() {
        let _ = writeln!(out, "Every mount detects every target in time.");
        return;
    }
    let _ = writeln!(out, "What limits the other mounts:\n");
    for (target, rows) in &undetected {
        let _ = writeln!(
            out,
            "- `{target}` is not detected at {}: {}.",
            mounts(rows.len()),
            mount_list(rows)
        );
    }
    for (target, rows) in &late {
        let _ = writeln!(
            out,
            "- `{target}` is detected too late (less than the stopping distance or its minimum warning) at {}: {}.",
            mounts(rows.len()),
            mount_list(rows)
        );
    }
}

/// A table of mounts: `header` (its two lines), then the first
/// [`BEST_LISTED`] rows, each its tilt and height and then `columns(row)`,
/// and how many more there are.
fn mount_table(out: &mut String, header: &str, rows: &[&Row], columns: impl Fn(&Row) -> String) {
    let _ = writeln!(out, "{header}");
    for r in rows.iter().take(BEST_LISTED) {
        let _ = writeln!(
            out,
            "| {} | {} | {} |",
            short_value(&format_value(r.tilt_deg)),
            short_value(&format_value(r.height_m)),
            columns(r)
        );
    }
    if rows.len() > BEST_LISTED {
        let _ = writeln!(
            out,
            "\n… and {} more (see sweep.csv).",
            rows.len() - BEST_LISTED
        );
    }
}

fn mounts(n: usize) -> String {
    if n == 1 {
        "1 mount".to_string()
    } else {
        format!("{n} mounts")
    }
}

fn mount_list(rows: &[&Row]) -> String {
    rows.iter()
        .map(|r| {
            format!(
                "{}° at {} m",
                short_value(&format_value(r.tilt_deg)),
                short_value(&format_value(r.height_m))
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn optional(v: Option<f64>) -> String {
    v.map_or_else(|| "–".to_string(), |v| format!("{v:.2}"))
}

fn list(values: &[String]) -> String {
    values
        .iter()
        .map(|v| short_value(v))
        .collect::<Vec<_>>()
        .join(", ")
}
