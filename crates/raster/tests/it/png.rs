//! PNG files: what is saved reads back pixel for pixel, and a file that
//! cannot be written is an error naming it.

use raster::{Heatmap, HeatmapStyle, RasterError, heatmap, read_png, save_png};

fn small_heatmap() -> Heatmap {
    Heatmap {
        title: "saved".into(),
        x_ticks: vec!["0".into(), "10".into(), "20".into()],
        y_ticks: vec!["0.5".into()],
        values: vec![Some(0.0), None, Some(1.0)],
        cell_text: vec!["a".into(), String::new(), "c".into()],
        value_range: [0.0, 1.0],
        missing_label: "none".into(),
        ..Heatmap::default()
    }
}

#[test]
fn a_saved_png_reads_back_as_the_same_image() {
    let img = heatmap(&small_heatmap(), (640, 400), &HeatmapStyle::default()).expect("draws");
    let path = std::env::temp_dir().join(format!("raster-test-{}.png", std::process::id()));
    save_png(&img, &path).expect("saves");
    let back = read_png(&path).expect("reads");
    std::fs::remove_file(&path).ok();
    assert_eq!(back, img);
}

#[test]
fn a_png_that_cannot_be_written_names_its_path() {
    let img = heatmap(&small_heatmap(), (640, 400), &HeatmapStyle::default()).expect("draws");
    let missing = std::path::Path::new("/nonexistent-dir/x.png");
    let e = save_png(&img, missing).unwrap_err();
    assert!(
        matches!(&e, RasterError::Save { path, .. } if path == missing),
        "{e}"
    );
    assert!(e.to_string().contains("/nonexistent-dir/x.png"), "{e}");
}
