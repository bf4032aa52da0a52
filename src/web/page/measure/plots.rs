//! The section's plots (one table of ids for drawing, clearing and export) and its exports.
use super::*;

pub(super) fn draw_waterfall() {
    let steps = with_app(|app| app.measure.waterfall.clone());
    dom::clear("measure-waterfall");
    if let Some(ol) = dom::by_id("measure-waterfall") {
        for s in &steps {
            let crit = s.delta_bic.map(|d| format!(", ΔBIC {d:.0}")).unwrap_or_default();
            let _ = ol.append_child(&dom::element("li", &format!("{}: NRMSE {:.4} ({} parameters{crit})", s.effects, s.nrmse, s.params)));
        }
    }
    let floor = with_app(|app| app.measure.report.as_ref().map(|r| r.noise_floor)).unwrap_or(f64::NAN);
    let bars: Vec<(String, f64, Option<f64>)> =
        steps.iter().enumerate().map(|(i, st)| (step_label(&steps, i), st.nrmse, st.held_out)).collect();
    plot::show("measure-plot-waterfall", Chart::waterfall(&bars, floor), false);
}

/// What a waterfall step changed: "paper model" first, then "+ effect" / "− effect".
pub(super) fn step_label(steps: &[Step], i: usize) -> String {
    let now = model_ids(&steps[i].effects);
    if i == 0 {
        return if steps[i].effects == "paper" { "paper model".into() } else { steps[i].effects.replace(',', " + ") };
    }
    let before = model_ids(&steps[i - 1].effects);
    let added: Vec<&str> = now.iter().copied().filter(|e| !before.contains(e)).collect();
    let removed: Vec<&str> = before.iter().copied().filter(|e| !now.contains(e)).collect();
    let mut parts: Vec<String> = added.iter().map(|e| format!("+ {e}")).collect();
    parts.extend(removed.iter().map(|e| format!("− {e}")));
    if parts.is_empty() {
        "refit".into()
    } else {
        parts.join(" ")
    }
}

/// Every plot of the section, for export and for clearing when the data go.
pub(super) const PLOT_IDS: [&str; 12] = [
    "measure-plot-waterfall",
    "measure-plot-drift",
    "measure-plot-overlay",
    "measure-plot-residual",
    "measure-plot-fx",
    "measure-plot-fv",
    "measure-plot-rv",
    "measure-plot-ra",
    "measure-plot-beq",
    "measure-plot-ceq",
    "measure-plot-harmonics",
    "measure-plot-acf",
];

pub(super) fn draw_plots() {
    let Some(plots) = with_app(|app| app.measure.plots.clone()) else { return };
    let chosen = dom::input_value("measure-test");
    let Some(tp) = plots.tests.iter().find(|t| t.file == chosen).or(plots.tests.first()) else { return };
    let xmm: Vec<f64> = tp.x.iter().map(|x| x * 1000.0).collect();
    let title = format!("{} ({:.2} Hz)", tp.file, tp.freq);
    // Measured data in ink, the model in blue, residuals in vermillion.
    let measured_model = |title: &str, x_label: &str, x: &[f64], dots: bool| {
        let m =
            if dots { Series::dots("measured", x, &tp.measured, plot::INK) } else { Series::line("measured", x, &tp.measured, plot::INK) };
        Chart::new(title, x_label, "force F / N").with(m).with(Series::line("model", x, &tp.model, plot::BLUE))
    };
    plot::show("measure-plot-overlay", measured_model(&format!("Measured vs model — {title}"), "time t / s", &tp.t, false), true);
    plot::show(
        "measure-plot-residual",
        Chart::new("Residual in time", "time t / s", "measured − model / N").with(Series::line("", &tp.t, &tp.residual, plot::VERMILLION)),
        true,
    );
    plot::show("measure-plot-fx", measured_model("Force–displacement loop", "displacement x / mm", &xmm, true), false);
    plot::show("measure-plot-fv", measured_model("Force–velocity loop", "velocity ẋ / (m/s)", &tp.v, true), false);
    plot::show(
        "measure-plot-rv",
        Chart::new("Residual against velocity", "velocity ẋ / (m/s)", "residual / N").with(Series::dots(
            "",
            &tp.v,
            &tp.residual,
            plot::VERMILLION,
        )),
        false,
    );
    plot::show(
        "measure-plot-ra",
        Chart::new("Residual against acceleration", "acceleration ẍ / (m/s²)", "residual / N").with(Series::dots(
            "",
            &tp.a,
            &tp.residual,
            plot::VERMILLION,
        )),
        false,
    );
    let f: Vec<f64> = plots.equivalent.iter().map(|e| e.freq).collect();
    let col = |g: fn(&crate::identify::plots::Equivalent) -> f64| plots.equivalent.iter().map(g).collect::<Vec<f64>>();
    let equivalent = |title: &str, y_label: &str, m: Vec<f64>, model: Vec<f64>| {
        Chart::new(title, "test frequency / Hz", y_label).with(Series::dots("measured", &f, &m, plot::INK)).with(Series::dots(
            "model",
            &f,
            &model,
            plot::BLUE,
        ))
    };
    plot::show(
        "measure-plot-beq",
        equivalent("Equivalent inertance b_eq(ω) (harmonic balance)", "b_eq / kg", col(|e| e.b_measured), col(|e| e.b_model)),
        false,
    );
    plot::show(
        "measure-plot-ceq",
        equivalent("Equivalent damping c_eq(ω) (harmonic balance)", "c_eq / (N·s/m)", col(|e| e.c_measured), col(|e| e.c_model)),
        false,
    );
    let k: Vec<f64> = (1..=tp.residual_harmonics.len()).map(|k| k as f64).collect();
    let mut harmonics = Chart::new("Residual harmonics of the test frequency", "harmonic k", "amplitude / N").with(Series::line(
        "",
        &k,
        &tp.residual_harmonics,
        plot::PURPLE,
    ));
    harmonics.series.push(Series::dots("", &k, &tp.residual_harmonics, plot::PURPLE));
    plot::show("measure-plot-harmonics", harmonics, false);
    let lag: Vec<f64> = (0..tp.whiteness.acf.len()).map(|k| k as f64).collect();
    plot::show(
        "measure-plot-acf",
        Chart::new(
            &format!("Residual autocorrelation ({})", if tp.whiteness.white { "white" } else { "not white: structure left" }),
            "lag / samples",
            "ACF",
        )
        .with(Series::line("", &lag, &tp.whiteness.acf, plot::GREEN))
        .rule("95 % band", tp.whiteness.band, plot::GREY)
        .rule("", -tp.whiteness.band, plot::GREY),
        false,
    );
    let tc: Vec<f64> = tp.cycles.iter().map(|c| c.t_mid).collect();
    let rc: Vec<f64> = tp.cycles.iter().map(|c| c.rms_residual).collect();
    // A drift needs cycles to drift over: below five, say so instead of drawing a few dots.
    const DRIFT_MIN_CYCLES: usize = 5;
    let drift_note = (tc.len() < DRIFT_MIN_CYCLES).then(|| {
        format!(
            "Drift over the cycles: {} holds {} whole cycle{}; a drift plot needs at least {DRIFT_MIN_CYCLES}. Choose a test with more cycles under “Test shown”.",
            tp.file,
            tc.len(),
            if tc.len() == 1 { "" } else { "s" }
        )
    });
    dom::set_text("measure-drift-note", drift_note.as_deref().unwrap_or(""));
    dom::set_hidden("measure-drift-note", drift_note.is_none());
    if drift_note.is_some() {
        plot::clear("measure-plot-drift");
    } else {
        plot::show(
            "measure-plot-drift",
            Chart::new("Drift over the cycles", "time of cycle / s", "RMS residual per cycle / N").with(Series::dots(
                "",
                &tc,
                &rc,
                plot::ORANGE,
            )),
            false,
        );
    }
    super::cards::draw_cards();
}

/// No data loaded: no plot frames, the empty state says what to do.
pub(super) fn clear_plots() {
    for id in PLOT_IDS {
        plot::clear(id);
    }
    dom::set_hidden("measure-drift-note", true);
}

pub(super) fn export_csv() {
    let Some(plots) = with_app(|app| app.measure.plots.clone()) else { return };
    let chosen = dom::input_value("measure-test");
    let Some(tp) = plots.tests.iter().find(|t| t.file == chosen).or(plots.tests.first()) else { return };
    let csv = export::columns_csv(
        &["time_s", "displacement_m", "velocity_m_per_s", "acceleration_m_per_s2", "force_measured_N", "force_model_N", "residual_N"],
        &[&tp.t, &tp.x, &tp.v, &tp.a, &tp.measured, &tp.model, &tp.residual],
    );
    export::text_file(
        &format!("# inerter-lab fit of {} with {} (decimated for plotting)\n{csv}", tp.file, plots.effects.join(",")),
        "text/csv",
        "inerter-fit.csv",
    );
}

pub(super) fn export_json() {
    let doc = with_app(|app| {
        serde_json::json!({
            "scenario": app.scenario,
            "fit": app.measure.report,
            // The diagnosis as `inerter-lab diagnose --json` prints it.
            "diagnosis": app.measure.diagnosis.as_ref().map(|d| crate::identify::output::to_json(&crate::identify::output::DiagnoseOutput::from(d))),
        })
    });
    export::text_file(&serde_json::to_string_pretty(&doc).unwrap_or_default(), "application/json", "inerter-fit.json");
}
