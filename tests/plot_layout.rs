//! Every kind of chart the page draws, drawn natively through plotters' SVG backend at the
//! widths of a phone, a tablet and a desktop (and at device pixel ratios 1–3): no text may
//! leave the canvas, no two texts may overlap, the SVG must hold every text drawn. Text boxes
//! come from the backend's own size estimate (0.7 em per byte natively, wider than real
//! glyphs), recorded as each text is drawn.
//!
//! The data are synthetic: sines, a 1/f spectrum and made-up NRMSE steps shaped like the page's.
use inerter_lab::plot::check::{text_problems, TextRecorder};
use inerter_lab::plot::{self, Chart, Series};
use plotters::prelude::*;
use std::f64::consts::PI;

fn charts() -> Vec<(&'static str, Chart)> {
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
    let sine = |a: f64, f: f64| t.iter().map(|t| a * (2.0 * PI * f * t).sin()).collect::<Vec<f64>>();
    let x: Vec<f64> = sine(20.0, 0.5);
    let v: Vec<f64> = t.iter().map(|t| 20.0 * PI * (PI * t).cos() / 1000.0).collect();
    let f_ideal = sine(1800.0, 0.5);
    let f_model = sine(2050.0, 0.5);
    let freq: Vec<f64> = (1..600).map(|i| i as f64 * 0.05).collect();
    let psd: Vec<f64> = freq.iter().map(|f| 0.02 / (1.0 + (f - 1.2).powi(2)) + 1e-6).collect();
    let big: Vec<f64> = t.iter().map(|t| 2.5e5 * t).collect();
    let tiny: Vec<f64> = t.iter().map(|t| 3e-5 * (t * 3.0).sin()).collect();
    vec![
        (
            "time",
            Chart::new("Force in time — sine 0.5 Hz, 20 mm (the paper's Fig. 4 test)", "time t / s", "force F / N")
                .with(Series::line("ideal inerter (b·ẍ)", &t, &f_ideal, plot::ORANGE))
                .with(Series::line("nonlinear model", &t, &f_model, plot::BLUE)),
        ),
        (
            "loop",
            Chart::new("Force–displacement loop", "displacement x / mm", "force F / N")
                .with(Series::dots("measured", &x, &f_model, plot::INK))
                .with(Series::line("model", &x, &f_ideal, plot::BLUE)),
        ),
        (
            "velocity",
            Chart::new("Force–velocity loop", "velocity ẋ / (m/s)", "force F / N").with(Series::line("", &v, &f_model, plot::BLUE)),
        ),
        (
            "psd",
            Chart::new("PSD of vertical body acceleration", "frequency / Hz", "PSD / ((m/s²)²/Hz)")
                .log_y()
                .with(Series::line("your car", &freq, &psd, plot::BLUE))
                .with(Series::line("ideal inerter", &freq, &psd.iter().map(|p| p * 1.3).collect::<Vec<_>>(), plot::ORANGE))
                .with(Series::line("Table 3", &freq, &psd.iter().map(|p| p * 0.8).collect::<Vec<_>>(), plot::GREEN)),
        ),
        ("large", Chart::new("Large values", "time t / s", "stiffness / (N/m)").with(Series::line("", &t, &big, plot::BLUE))),
        ("small", Chart::new("Small values", "time t / s", "drift / m").with(Series::dots("", &t, &tiny, plot::VERMILLION))),
        (
            "waterfall",
            Chart::waterfall(
                &[
                    ("paper model".into(), 0.081, None),
                    ("+ quadratic".into(), 0.034, Some(0.04)),
                    ("+ backlash (dead band)".into(), 0.0121, Some(0.013)),
                    ("+ compressibility".into(), 0.0119, None),
                    ("+ offset".into(), 0.0118, Some(0.0125)),
                ],
                0.0115,
            ),
        ),
        (
            "acf",
            Chart::new("Residual autocorrelation (not white: structure left)", "lag / samples", "ACF")
                .with(Series::line("", &t[..200], &sine(1.0, 0.3)[..200], plot::GREEN))
                .rule("95 % band", 0.14, plot::GREY)
                .rule("", -0.14, plot::GREY),
        ),
    ]
}

#[test]
fn no_text_leaves_the_canvas_or_overlaps_another() {
    let mut drawn = 0;
    for (name, chart) in charts() {
        for css_w in [360u32, 800, 1400] {
            for dpr in [1.0, 2.0, 3.0] {
                let (w, h) = ((css_w as f64 * dpr) as u32, (300.0 * dpr) as u32);
                let mut svg = String::new();
                let texts = {
                    let rec = TextRecorder::new(SVGBackend::with_string(&mut svg, (w, h)));
                    let texts = rec.texts.clone();
                    let root = rec.into_drawing_area();
                    let frame = plot::draw(&root, dpr, &chart).unwrap_or_else(|e| panic!("{name} at {css_w} px: {e}"));
                    assert!(frame.right - frame.left > (w as i32) / 2, "{name} at {css_w} px: plot area {frame:?} under half the width");
                    drop(root);
                    let t = texts.borrow().clone();
                    t
                };
                let problems = text_problems(&texts, w as i32, h as i32);
                assert!(problems.is_empty(), "{name} at {css_w} px, DPR {dpr}: {problems:#?}");
                // The title, an axis label and at least two ticks per axis made it.
                assert!(texts.len() >= 5, "{name} at {css_w} px: only {:?}", texts.iter().map(|t| &t.text).collect::<Vec<_>>());
                assert_eq!(svg.matches("<text").count(), texts.len(), "{name}: SVG texts vs recorded");
                // PLOT_SVG_DIR=dir keeps the drawings to look at.
                if let (Ok(dir), true) = (std::env::var("PLOT_SVG_DIR"), dpr == 1.0) {
                    std::fs::write(format!("{dir}/{name}-{css_w}.svg"), &svg).unwrap();
                }
                drawn += 1;
            }
        }
    }
    assert_eq!(drawn, 8 * 9);
}

#[test]
fn titles_shorten_and_ticks_thin_out_on_a_phone() {
    let (_, chart) = charts().into_iter().next().unwrap();
    let count = |css_w: u32| {
        let mut svg = String::new();
        let rec = TextRecorder::new(SVGBackend::with_string(&mut svg, (css_w, 300)));
        let texts = rec.texts.clone();
        let root = rec.into_drawing_area();
        plot::draw(&root, 1.0, &chart).unwrap();
        drop(root);
        let t = texts.borrow().clone();
        t
    };
    let phone = count(360);
    let desk = count(1400);
    // On the phone the title wraps (two lines) or is shortened; on the desktop it is whole.
    assert!(desk.iter().any(|t| t.text == chart.title), "desktop title whole");
    assert!(!phone.iter().any(|t| t.text == chart.title), "phone title not drawn whole");
    // No tick label ends in ".0".
    assert!(phone.iter().chain(&desk).all(|t| !t.text.ends_with(".0")), "trailing .0");
    let x_ticks = |v: &[inerter_lab::plot::check::TextBox]| v.iter().filter(|t| t.text.parse::<f64>().is_ok() && t.y0 > 240).count();
    assert!(
        x_ticks(&desk) > x_ticks(&phone),
        "more x ticks on the wide canvas: {} vs {}: {desk:?} {phone:?}",
        x_ticks(&desk),
        x_ticks(&phone)
    );
}

#[test]
fn frame_maps_pixels_back_to_data() {
    let (_, chart) = charts().swap_remove(3); // log y
    let mut svg = String::new();
    let root = TextRecorder::new(SVGBackend::with_string(&mut svg, (800, 300))).into_drawing_area();
    let f = plot::draw(&root, 1.0, &chart).unwrap();
    let (px, py) = f.to_pixel(10.0, 1e-4).unwrap();
    let (x, y) = f.to_data(px, py);
    assert!((x - 10.0).abs() < 0.05 && (y / 1e-4 - 1.0).abs() < 0.02, "{x} {y}");
    assert!(f.contains(px, py));
}

#[test]
fn the_device_drawing_keeps_its_labels_apart() {
    let mut geometries = vec![inerter_lab::inerter::Geometry::default()];
    let mut g = geometries[0];
    g.r3 = 0.004;
    g.turns = 30.0;
    geometries.push(g);
    let mut g = geometries[0];
    g.r4 = 0.05;
    g.turns = 3.0;
    geometries.push(g);
    for (gi, g) in geometries.into_iter().enumerate() {
        // 300–340: the drawing's width inside its card on 360–390 px phones.
        for css_w in [300u32, 320, 340, 360, 800, 1400] {
            for dpr in [1.0, 2.0] {
                let (w, h) = ((css_w as f64 * dpr) as u32, (320.0 * dpr) as u32);
                let mut svg = String::new();
                let rec = TextRecorder::new(SVGBackend::with_string(&mut svg, (w, h)));
                let texts = rec.texts.clone();
                let root = rec.into_drawing_area();
                plot::device::draw(&root, dpr, &g).unwrap();
                drop(root);
                let texts = texts.borrow().clone();
                let problems = text_problems(&texts, w as i32, h as i32);
                assert!(problems.is_empty(), "device {g:?} at {css_w} px, DPR {dpr}: {problems:#?}");
                // Every dimension is named in the key.
                for k in ["r1 ", "r2 ", "r3 ", "r4 ", "h ", "n ", "l0 "] {
                    assert!(texts.iter().any(|t| t.text.starts_with(k)), "{k} missing at {css_w} px");
                }
                // Table 1's drawing tags every radius bar it draws. This backend's font metrics
                // are smaller than a browser's, where r2's tag lost its place above the bar to
                // r1's at 390 px (now it goes beside the bar): that case is seen only in
                // ./lab screenshots (designer-390.png), not here.
                if gi == 0 {
                    for tag in ["r1", "r2", "r3", "r4"] {
                        assert!(texts.iter().any(|t| t.text == tag), "the {tag} bar has no tag at {css_w} px, DPR {dpr}");
                    }
                }
                assert!(svg.contains("<circle"), "channel sections drawn");
                if let (Ok(dir), true) = (std::env::var("PLOT_SVG_DIR"), dpr == 1.0) {
                    std::fs::write(format!("{dir}/device-{}-{css_w}.svg", g.turns), &svg).unwrap();
                }
            }
        }
    }
}

/// The legend sits in a corner of the plot area only where it covers few of the data: at most
/// 0.2 % of each chart's points (and lines sampled every 3 px) fall under it; charts with empty
/// corners (a loop's, a spectrum's, the waterfall's) do put it there, freeing the band.
#[test]
fn a_legend_in_a_corner_covers_few_data_points() {
    let mut in_corner = Vec::new();
    for (name, chart) in charts() {
        for css_w in [360u32, 800, 1400] {
            for dpr in [1.0, 2.0] {
                let (w, h) = ((css_w as f64 * dpr) as u32, (300.0 * dpr) as u32);
                let mut svg = String::new();
                let root = TextRecorder::new(SVGBackend::with_string(&mut svg, (w, h))).into_drawing_area();
                let f = plot::draw(&root, dpr, &chart).unwrap();
                drop(root);
                let Some((x0, y0, x1, y1)) = f.legend else { continue };
                assert!(
                    x0 >= f.left && x1 <= f.right && y0 >= f.top && y1 <= f.bottom,
                    "{name} at {css_w} px: legend {:?} outside {f:?}",
                    f.legend
                );
                // The series' own points, counted independently of the layout's sampling.
                let bars = !chart.categories.is_empty();
                let pts: Vec<(f64, f64)> = chart
                    .series
                    .iter()
                    .flat_map(|s| s.x.iter().zip(&s.y).enumerate().map(move |(i, (x, y))| (if bars { i as f64 } else { *x }, *y)))
                    .filter_map(|(x, y)| f.to_pixel(x, y))
                    .filter(|p| f.contains(p.0, p.1))
                    .collect();
                let under = pts.iter().filter(|p| p.0 >= x0 as f64 && p.0 <= x1 as f64 && p.1 >= y0 as f64 && p.1 <= y1 as f64).count();
                assert!(
                    under as f64 <= 0.002 * pts.len() as f64,
                    "{name} at {css_w} px, DPR {dpr}: {under} of {} points under the legend",
                    pts.len()
                );
                let sampled = plot::data_pixels(&chart, &f, 3.0 * dpr);
                let under = sampled.iter().filter(|p| p.0 >= x0 as f64 && p.0 <= x1 as f64 && p.1 >= y0 as f64 && p.1 <= y1 as f64).count();
                assert!(
                    under as f64 <= 0.002 * sampled.len() as f64,
                    "{name} at {css_w} px: {under} of {} drawn pixels under the legend",
                    sampled.len()
                );
                if css_w == 800 && dpr == 1.0 {
                    in_corner.push(name);
                }
            }
        }
    }
    for name in ["loop", "psd", "waterfall"] {
        assert!(in_corner.contains(&name), "{name}: legend not in a corner at 800 px (corners used: {in_corner:?})");
    }
    // A time plot's sine fills its corners: there the legend keeps its band.
    assert!(!in_corner.contains(&"time"), "time plot legend over the data");
}

/// A log axis over one to two decades (the waterfall's NRMSE, a short PSD) keeps its tick
/// labels apart: each y label clears the one below it by at least half a label height, and at
/// least two are drawn. (Before, below two decades every 1-2-5 tick was returned whatever the
/// plot's height, and a label needed to clear its neighbour by only 2 px: "0.02" sat on "0.01".)
#[test]
fn log_axis_tick_labels_stay_apart_over_one_to_two_decades() {
    let mut checked = 0;
    for (lo, hi) in [(0.0013f64, 0.08), (0.0095, 0.081), (0.004, 0.06), (0.0021, 0.09), (0.012, 0.2)] {
        let steps: Vec<(String, f64, Option<f64>)> = [hi, hi * 0.5, (hi * lo).sqrt(), lo * 1.3, lo]
            .iter()
            .enumerate()
            .map(|(i, v)| (format!("step {i}"), *v, Some(v * 1.1)))
            .collect();
        let waterfall = Chart::waterfall(&steps, lo * 0.95);
        let f: Vec<f64> = (1..200).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = f.iter().map(|f| lo + (hi - lo) * (f / 20.0).powi(2)).collect();
        let line = Chart::new("PSD", "frequency / Hz", "PSD").log_y().with(Series::line("", &f, &y, plot::BLUE));
        for chart in [&waterfall, &line] {
            for css_w in [360u32, 800, 1400] {
                for css_h in (150..=320).step_by(10) {
                    for dpr in [1.0, 2.0, 3.0] {
                        let (w, h) = ((css_w as f64 * dpr) as u32, (css_h as f64 * dpr) as u32);
                        let mut svg = String::new();
                        let rec = TextRecorder::new(SVGBackend::with_string(&mut svg, (w, h)));
                        let texts = rec.texts.clone();
                        let root = rec.into_drawing_area();
                        let frame = plot::draw(&root, dpr, chart).unwrap();
                        drop(root);
                        let mut ticks: Vec<_> =
                            texts.borrow().iter().filter(|t| t.x1 <= frame.left && t.y0 + t.y1 >= 2 * frame.top - 2).cloned().collect();
                        ticks.sort_by_key(|t| t.y0);
                        let at = format!("{} [{lo}, {hi}] at {css_w}×{css_h} px, DPR {dpr}", chart.title);
                        assert!(ticks.len() >= 2, "{at}: y ticks {ticks:?} in {:?} of {frame:?}", texts.borrow());
                        for p in ticks.windows(2) {
                            let half = (p[1].y1 - p[1].y0) / 2;
                            assert!(
                                p[1].y0 - p[0].y1 >= half,
                                "{at}: {:?} and {:?} {} px apart, under half a label ({half} px)",
                                p[0].text,
                                p[1].text,
                                p[1].y0 - p[0].y1
                            );
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    assert_eq!(checked, 5 * 2 * 3 * 18 * 3);
}
