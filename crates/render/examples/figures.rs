//! Renders the three views of a synthetic room to PNG files.
//!
//! ```text
//! cargo run -p render --example figures -- [OUT_DIR] [WIDTHxHEIGHT]
//! ```
//! writes `top.png`, `top_by_height.png`, `3d.png`, `3d_outline.png` and
//! `scan.png` into OUT_DIR (default: `figures`), at 1600x900 by default.

use std::path::PathBuf;
use std::process::ExitCode;

use render::synthetic::{Room, tilted_scan};
use render::{Colouring, ObstacleDraw, RenderError, Renderer, Style, save_png};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn parse_size(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once('x')?;
    Some((w.parse().ok()?, h.parse().ok()?))
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "figures".into()));
    let size = match args.next() {
        Some(text) => {
            parse_size(&text).ok_or_else(|| format!("size {text:?} is not WIDTHxHEIGHT"))?
        }
        None => (1600, 900),
    };
    std::fs::create_dir_all(&out)?;
    let mut renderer = Renderer::new()?;
    println!("adapter: {}", renderer.adapter_name());

    let room = Room::new(16.0, 0.05, 60, 1);
    let style = Style::default();
    let by_height = Style {
        colouring: Colouring::ByHeight,
        ..Style::default()
    };
    let outline = Style {
        obstacles_3d: ObstacleDraw::Outline,
        ..Style::default()
    };
    let figures: [(&str, Result<render::RgbaImage, RenderError>); 5] = [
        ("top.png", renderer.top(&room.top_scene(), size, &style)),
        (
            "top_by_height.png",
            renderer.top(&room.top_scene(), size, &by_height),
        ),
        ("3d.png", renderer.view_3d(&room.scene_3d(), size, &style)),
        (
            "3d_outline.png",
            renderer.view_3d(&room.scene_3d(), size, &outline),
        ),
        (
            "scan.png",
            renderer.scan(&tilted_scan(0.9, 20f64.to_radians()), size, &style),
        ),
    ];
    for (name, image) in figures {
        let path = out.join(name);
        save_png(&image?, &path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
