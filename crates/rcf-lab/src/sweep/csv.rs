//! The CSV files of a sweep or of a shard of one, and the merge of shards into the whole grid.

use super::bisection::Bracket;
use super::grid::{CellResult, Shard, SweepGrid};
use anyhow::{anyhow, bail, ensure, Context, Result};
use std::path::Path;

/// The largest sweep CSV file [`read_csv`] reads \[bytes\] (256 MiB: about 1.7 million rows of
/// ~150 bytes; a larger grid is merged from shards).
pub const MAX_CSV_BYTES: u64 = 256 << 20;

/// The column names of the CSV files.
pub const CSV_COLUMNS: &str = "direction_deg,phase,largest_force_held_N,smallest_force_fell_N,status,trials,restarts,first_bisection_held_N,max_roll_deg,max_pitch_deg,lateral_displacement_m,displacement_along_push_m";

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// The CSV text of `rows` of `grid` (a shard line follows the grid line unless `shard` is the
/// whole grid). Numbers are written in Rust's shortest round-trip form, so reading them back gives
/// the same bits.
pub fn to_csv(grid: &SweepGrid, shard: Shard, rows: &[CellResult]) -> String {
    let mut s = grid.header();
    s.push('\n');
    if shard.count > 1 {
        s.push_str(&format!("# shard {shard}: cells with index % {} == {}\n", shard.count, shard.index));
    }
    s.push_str(CSV_COLUMNS);
    s.push('\n');
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.direction_deg,
            r.phase,
            opt(r.largest_force_held),
            opt(r.smallest_force_fell),
            r.status.name(),
            r.trials,
            r.restarts,
            opt(r.first_largest_held),
            opt(r.max_roll_deg),
            opt(r.max_pitch_deg),
            opt(r.lateral_displacement),
            opt(r.displacement_along_push)
        ));
    }
    s
}

/// Writes [`to_csv`] to `path`.
pub fn write_csv(path: &Path, grid: &SweepGrid, shard: Shard, rows: &[CellResult]) -> Result<()> {
    crate::output::write(path, to_csv(grid, shard, rows).as_bytes())
}

/// A parsed CSV file of a sweep or of a shard of one.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFile {
    /// Name used in error messages (usually the path).
    pub name: String,
    /// The grid of the file's header.
    pub grid: SweepGrid,
    /// The shard the file declares ([`Shard::ALL`] without a shard line).
    pub shard: Shard,
    /// The rows with their line numbers (1-based).
    pub rows: Vec<(usize, CellResult)>,
}

/// Parses the CSV text of a sweep file; `name` is used in error messages.
pub fn parse_csv(name: &str, text: &str) -> Result<SweepFile> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (_, first) = lines.next().ok_or_else(|| anyhow!("{name}: expected a sweep CSV file, found an empty file"))?;
    let grid = SweepGrid::from_header(first).with_context(|| format!("{name}: line 1"))?;
    let mut shard = Shard::ALL;
    let mut columns_seen = false;
    let mut rows = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix("# shard ") {
            ensure!(!columns_seen && rows.is_empty(), "{name}: line {n}: the shard line must come before the rows");
            let spec = rest.split(':').next().unwrap_or("").trim();
            shard = spec.parse().with_context(|| format!("{name}: line {n}"))?;
            continue;
        }
        if line.starts_with('#') {
            continue;
        }
        if !columns_seen {
            ensure!(line == CSV_COLUMNS, "{name}: line {n}: expected the column names '{CSV_COLUMNS}', found '{line}'");
            columns_seen = true;
            continue;
        }
        rows.push((n, parse_row(line).with_context(|| format!("{name}: line {n}"))?));
    }
    ensure!(columns_seen, "{name}: expected a line of column names '{CSV_COLUMNS}', found none");
    Ok(SweepFile { name: name.to_string(), grid, shard, rows })
}

fn parse_row(line: &str) -> Result<CellResult> {
    let f: Vec<&str> = line.split(',').collect();
    let want = CSV_COLUMNS.split(',').count();
    ensure!(f.len() == want, "expected {want} comma-separated fields, found {} in '{line}'", f.len());
    let cols: Vec<&str> = CSV_COLUMNS.split(',').collect();
    let num = |i: usize| -> Result<f64> {
        f[i].parse::<f64>().map_err(|_| anyhow!("expected a number for {}, found '{}'", cols[i], f[i]))
    };
    let opt_num = |i: usize| -> Result<Option<f64>> {
        if f[i].is_empty() {
            Ok(None)
        } else {
            num(i).map(Some)
        }
    };
    let whole = |i: usize| -> Result<usize> {
        f[i].parse::<usize>().map_err(|_| anyhow!("expected a whole number for {}, found '{}'", cols[i], f[i]))
    };
    let r = CellResult {
        direction_deg: num(0)?,
        phase: num(1)?,
        largest_force_held: opt_num(2)?,
        smallest_force_fell: opt_num(3)?,
        status: f[4].parse()?,
        trials: whole(5)?,
        restarts: whole(6)?,
        first_largest_held: opt_num(7)?,
        max_roll_deg: opt_num(8)?,
        max_pitch_deg: opt_num(9)?,
        lateral_displacement: opt_num(10)?,
        displacement_along_push: opt_num(11)?,
    };
    let consistent = match r.status {
        Bracket::Bracketed => r.largest_force_held.is_some() && r.smallest_force_fell.is_some(),
        Bracket::HeldAtMax => r.largest_force_held.is_some() && r.smallest_force_fell.is_none(),
        Bracket::FellAtMin => r.largest_force_held.is_none() && r.smallest_force_fell.is_some(),
    };
    ensure!(consistent, "status {} does not match the force columns in '{line}'", r.status.name());
    Ok(r)
}

/// Reads and parses a sweep CSV file.
pub fn read_csv(path: &Path) -> Result<SweepFile> {
    let text = crate::output::read_text(path, MAX_CSV_BYTES)?;
    parse_csv(&path.display().to_string(), &text)
}

/// Checks that a row's numbers can come from a cell of `grid`: forces within the bisection's
/// range (the largest held below the smallest fell), at least one trial, finite metrics.
fn check_row(grid: &SweepGrid, r: &CellResult) -> Result<()> {
    let b = &grid.bisection;
    for (name, v) in [("largest_force_held_N", r.largest_force_held), ("smallest_force_fell_N", r.smallest_force_fell)]
    {
        if let Some(f) = v {
            ensure!(
                f.is_finite() && f >= b.lo && f <= b.hi,
                "{name}: expected a force in the grid's range [{}, {}] N, found {f}",
                b.lo,
                b.hi
            );
        }
    }
    if let (Some(h), Some(f)) = (r.largest_force_held, r.smallest_force_fell) {
        ensure!(h < f, "expected largest_force_held_N below smallest_force_fell_N, found {h} and {f}");
    }
    if let Some(f) = r.first_largest_held {
        ensure!(
            f.is_finite() && f >= b.lo && f <= b.hi,
            "first_bisection_held_N: expected a force in [{}, {}] N, found {f}",
            b.lo,
            b.hi
        );
    }
    ensure!(r.trials >= 1, "trials: expected at least 1, found {}", r.trials);
    ensure!(r.restarts <= r.trials, "restarts: expected at most the trials ({}), found {}", r.trials, r.restarts);
    for (name, v) in [
        ("max_roll_deg", r.max_roll_deg),
        ("max_pitch_deg", r.max_pitch_deg),
        ("lateral_displacement_m", r.lateral_displacement),
        ("displacement_along_push_m", r.displacement_along_push),
    ] {
        if let Some(x) = v {
            ensure!(x.is_finite(), "{name}: expected a finite number, found {x}");
        }
    }
    Ok(())
}

/// Merges shard files into the rows of the whole grid (cell order), checking that they come from
/// the same grid, that every row is a cell of the grid in the shard its file declares, and that
/// every cell appears exactly once.
pub fn merge(files: &[SweepFile]) -> Result<(SweepGrid, Vec<CellResult>)> {
    let first = files.first().ok_or_else(|| anyhow!("expected at least one shard file to merge, found none"))?;
    let grid = first.grid;
    // Cells found, by index: a map (not a vector of every cell) so that a grid line with many
    // cells and few rows costs only its rows.
    let mut slots: std::collections::BTreeMap<usize, (usize, usize, CellResult)> = Default::default();
    for (fi, f) in files.iter().enumerate() {
        ensure!(
            f.grid == grid,
            "{} comes from another grid than {}: expected '{}', found '{}'",
            f.name,
            first.name,
            grid.header(),
            f.grid.header()
        );
        for &(line, r) in &f.rows {
            let c = grid.find_cell(r.direction_deg, r.phase).ok_or_else(|| {
                anyhow!(
                    "{} line {line}: direction {}°, phase {} is not a cell of the grid ({} directions × {} phases)",
                    f.name,
                    r.direction_deg,
                    r.phase,
                    grid.directions,
                    grid.phases
                )
            })?;
            check_row(&grid, &r).with_context(|| format!("{} line {line}", f.name))?;
            ensure!(
                f.shard.contains(c.index),
                "{} line {line}: cell {} (direction {}°, phase {}) does not belong to shard {} that the file declares",
                f.name,
                c.index,
                c.direction_deg,
                c.phase,
                f.shard
            );
            if let Some(&(pf, pl, _)) = slots.get(&c.index) {
                bail!(
                    "cell (direction {}°, phase {}) appears twice: in {} line {pl} and in {} line {line}",
                    c.direction_deg,
                    c.phase,
                    files[pf].name,
                    f.name
                );
            }
            slots.insert(c.index, (fi, line, r));
        }
    }
    let missing = grid.cell_count() - slots.len();
    if missing > 0 {
        let examples: Vec<String> = (0..grid.cell_count())
            .filter(|i| !slots.contains_key(i))
            .take(5)
            .map(|i| {
                let c = grid.cell(i);
                format!("(direction {}°, phase {})", c.direction_deg, c.phase)
            })
            .collect();
        let mut msg = format!(
            "expected all {} cells of the grid, found {} missing: {}{}",
            grid.cell_count(),
            missing,
            examples.join(", "),
            if missing > 5 { ", …" } else { "" }
        );
        let n = first.shard.count;
        if files.iter().all(|f| f.shard.count == n) {
            let absent: Vec<String> = (0..n)
                .filter(|&i| !files.iter().any(|f| f.shard.index == i))
                .map(|i| Shard { index: i, count: n }.to_string())
                .collect();
            if !absent.is_empty() {
                msg.push_str(&format!("; no file for shard(s) {}", absent.join(", ")));
            }
        }
        bail!(msg);
    }
    Ok((grid, slots.into_values().map(|s| s.2).collect()))
}
