//! PNG charts: the file decodes to the requested size, the series' colours are drawn, bad data
//! gets a typed error and leaves an existing file untouched.

use std::path::PathBuf;

use sph_post::output::OutputError;
use sph_post::plot::Chart;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sph-post-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Decodes an RGB PNG: (width, height, pixels).
fn decode(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn count_colour(px: &[u8], rgb: [u8; 3]) -> usize {
    px.chunks_exact(3).filter(|p| *p == rgb).count()
}

#[test]
fn line_chart_decodes_at_its_size_with_its_series_drawn() {
    let path = tmp("line.png");
    let pts: Vec<(f64, f64)> = (0..50).map(|k| (k as f64 * 0.1, (k as f64 * 0.1).sin())).collect();
    Chart::new("sine", "x (m)", "y (m)").line("sin x", &pts).write_png(&path, 640, 400).unwrap();
    let (w, h, px) = decode(&path);
    assert_eq!((w, h), (640, 400));
    // The first palette colour (31, 119, 180) draws the line: a 2-pixel line over ~500 pixels.
    let blue = count_colour(&px, [31, 119, 180]);
    assert!(blue > 400, "{blue} line pixels");
    // Text was rendered: some dark grey or black pixels exist beside the white background.
    assert!(px.chunks_exact(3).filter(|p| p[0] < 80 && p[1] < 80 && p[2] < 80).count() > 200);
}

#[test]
fn log_histogram_and_points_draw() {
    let path = tmp("hist.png");
    let bars = [(1e-9, 1e-8, 3.0), (1e-8, 1e-7, 0.0), (1e-7, 1e-6, 7.0)];
    Chart::new("droplets", "volume (m^3)", "count")
        .log_x()
        .bars("run", &bars)
        .points("fit", &[(5e-9, 2.0), (5e-7, 6.0)])
        .write_png(&path, 400, 300)
        .unwrap();
    let (_, _, px) = decode(&path);
    // Bars are drawn in the first colour mixed 60 % over white.
    let bar = [
        (31.0f64 * 0.6 + 255.0 * 0.4) as u8,
        (119.0f64 * 0.6 + 255.0 * 0.4) as u8,
        (180.0f64 * 0.6 + 255.0 * 0.4) as u8,
    ];
    let n = px.chunks_exact(3).filter(|p| p.iter().zip(bar).all(|(a, b)| a.abs_diff(b) <= 1)).count();
    assert!(n > 1000, "{n} bar pixels");
    assert!(count_colour(&px, [214, 39, 40]) > 20, "points drawn in the second colour");
}

#[test]
fn bad_data_is_a_typed_error_and_leaves_the_old_file() {
    let path = tmp("keep.png");
    Chart::new("a", "x", "y").line("ok", &[(0.0, 0.0), (1.0, 1.0)]).write_png(&path, 300, 200).unwrap();
    let before = std::fs::read(&path).unwrap();
    let nan =
        Chart::new("a", "x", "y").line("bad", &[(0.0, 0.0), (1.0, f64::NAN)]).write_png(&path, 300, 200);
    assert!(
        matches!(nan, Err(OutputError::NotFinite { ref field, index: 1, .. }) if field == "bad"),
        "{nan:?}"
    );
    let log = Chart::new("a", "x", "y").log_y().line("neg", &[(0.0, -1.0)]).write_png(&path, 300, 200);
    assert!(
        matches!(log, Err(OutputError::Plot { ref message, .. }) if message.contains("y = -1")),
        "{log:?}"
    );
    let empty = Chart::new("a", "x", "y").write_png(&path, 300, 200);
    assert!(matches!(empty, Err(OutputError::Plot { .. })), "{empty:?}");
    let size = Chart::new("a", "x", "y").line("ok", &[(0.0, 0.0)]).write_png(&path, 10, 200);
    assert!(
        matches!(size, Err(OutputError::Plot { ref message, .. }) if message.contains("10 x 200")),
        "{size:?}"
    );
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let missing =
        Chart::new("a", "x", "y").line("ok", &[(0.0, 0.0)]).write_png(&tmp("no/such/dir.png"), 300, 200);
    assert!(matches!(missing, Err(OutputError::Io { .. })), "{missing:?}");
}
