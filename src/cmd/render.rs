//! `cowcatcher render`: one figure of a scenario at a moment of its run;
//! and the figure writer behind `cowcatcher run --figures`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

use anyhow::Context as _;
use figures::{CameraPlacement, Snapshot, View};
use render::{Renderer, Style};
use scenario::{NoObserver, Outcome, RunOptions, Scenario};

/// Arguments of `cowcatcher render`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The figure: top (the map from above), 3d (the map in perspective),
    /// scan (the last scan in its own plane) or types (the map from above
    /// coloured by object type).
    #[arg(long, value_parser = parse_view)]
    pub view: View,
    /// Simulate up to this time, seconds (default: the scenario's end).
    #[arg(long, value_name = "T")]
    pub at_s: Option<f64>,
    /// The image's size, pixels.
    #[arg(long, value_name = "WxH", default_value = "1600x900", value_parser = parse_size)]
    pub size: (u32, u32),
    /// The PNG file to write.
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
    #[command(flatten)]
    pub camera: CameraArgs,
}

/// Where the `3d` view's camera stands, relative to the robot (each
/// defaults to [`CameraPlacement::default`]: 8 m behind, 3 m left, 6.5 m
/// up, looking at the floor 1.5 m ahead, 55° field of view).
#[derive(clap::Args)]
pub struct CameraArgs {
    /// The 3d camera's distance behind the robot, metres (negative: in front).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub camera_back_m: Option<f64>,
    /// The 3d camera's offset to the robot's left, metres (negative: right).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub camera_left_m: Option<f64>,
    /// The 3d camera's height above the floor, metres.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub camera_up_m: Option<f64>,
    /// The floor point the 3d camera looks at, this far ahead of the robot, metres.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub camera_ahead_m: Option<f64>,
    /// The 3d camera's vertical field of view, degrees.
    #[arg(long, value_name = "DEG")]
    pub camera_fov_deg: Option<f64>,
}

impl CameraArgs {
    /// The placement: the default's, with what was given replaced; refused
    /// when it cannot see anything.
    pub fn placement(&self) -> anyhow::Result<CameraPlacement> {
        let d = CameraPlacement::default();
        let placement = CameraPlacement {
            back_m: self.camera_back_m.unwrap_or(d.back_m),
            left_m: self.camera_left_m.unwrap_or(d.left_m),
            up_m: self.camera_up_m.unwrap_or(d.up_m),
            ahead_m: self.camera_ahead_m.unwrap_or(d.ahead_m),
            fov_deg: self.camera_fov_deg.unwrap_or(d.fov_deg),
        };
        placement
            .check()
            .map_err(|why| anyhow::anyhow!("--camera-*: {why}"))?;
        Ok(placement)
    }
}

fn parse_view(text: &str) -> Result<View, String> {
    text.parse()
        .map_err(|e: figures::FigureError| e.to_string())
}

/// `WxH` in pixels, both at least 1.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{text:?} is not WIDTHxHEIGHT in pixels, e.g. 1600x900");
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

/// Runs `cowcatcher render`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(t) = args.at_s {
        anyhow::ensure!(
            t.is_finite() && t >= 0.0,
            "--at-s {t}: needs a time of 0 s or more"
        );
    }
    let camera = args.camera.placement()?;
    let scenario = Scenario::load(&args.scenario)?;
    let outcome = scenario::run(
        &scenario,
        RunOptions { until_s: args.at_s },
        &mut NoObserver,
    )
    .with_context(|| format!("scenario {}", scenario.file.display()))?;
    let snapshot = Snapshot {
        camera,
        ..Snapshot::of_run(&scenario, &outcome)
    };
    let mut renderer = Renderer::new()?;
    let image = snapshot.render(&mut renderer, args.view, args.size, &Style::default())?;
    render::save_png(&image, &args.out)?;
    println!(
        "wrote {}: the {} view of {} at {:.2} s, {}x{}",
        args.out.display(),
        args.view,
        scenario.name,
        snapshot.t_s(),
        args.size.0,
        args.size.1
    );
    Ok(ExitCode::SUCCESS)
}

/// Writes every finished run's three figures into one folder, as
/// `DIR/<scenario>-top.png`, `-3d.png` and `-scan.png`, with one renderer
/// shared by the workers.
pub struct FigureWriter {
    dir: PathBuf,
    renderer: Mutex<Renderer>,
}

impl FigureWriter {
    /// The size of the figures `cowcatcher run --figures` writes.
    pub const SIZE: (u32, u32) = (1600, 900);

    /// Opens the renderer (so a machine without one fails before the runs)
    /// and creates `dir`.
    pub fn new(dir: &Path) -> anyhow::Result<FigureWriter> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the figures folder {}", dir.display()))?;
        Ok(FigureWriter {
            dir: dir.to_owned(),
            renderer: Mutex::new(Renderer::new()?),
        })
    }

    /// Writes the figures of one finished run.
    pub fn write(&self, scenario: &Scenario, outcome: &Outcome) -> anyhow::Result<()> {
        let mut renderer = self
            .renderer
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        Snapshot::of_run(scenario, outcome)
            .write_figures(
                &mut renderer,
                &self.dir,
                &scenario.name,
                Self::SIZE,
                &Style::default(),
            )
            .with_context(|| format!("figures of scenario {}", scenario.name))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_width_by_height_in_whole_pixels() {
        assert_eq!(parse_size("1600x900"), Ok((1600, 900)));
        assert_eq!(parse_size("64X48"), Ok((64, 48)));
        for bad in ["1600", "0x900", "16x-9", "x", "1.5x2", ""] {
            assert!(parse_size(bad).is_err(), "{bad:?}");
        }
    }
}
