//! Time series on the `sim_time` timeline, logged as columns. Per joint, every controller in
//! the same plot: q with q_d, e, and e after the transient (so that the steady-state errors the
//! study reports are not flattened by the initial 10 deg). Per controller, every joint in the
//! same plot: s (sigma for SFSSMC), tau (mean and band between recorded samples), and log10 V_s
//! of (15), so that one law's chatter (thousands of N m) does not flatten another's torques. Shared: tau_p and ||s||. Positions and errors in
//! degrees, or millimetres for a prismatic joint (plots are reports, `study::units`), the rest
//! in SI units.

use anyhow::Result;
use control::Run;
use dynamics::{Data, Model};
use rerun::{RecordingStream, TimeColumn};

use crate::palette;
use crate::plot_frame::Plots;

/// Sends `values` (one per time) to `path` as a scalar column, and sketches it into `plots`
/// as a series of the plot whose origin is `plot` (for its range and legend).
fn send_series(
    rec: &RecordingStream,
    plots: &mut Plots,
    plot: &str,
    path: &str,
    times: &[f64],
    values: impl IntoIterator<Item = f64>,
) -> Result<()> {
    let values: Vec<f64> = values.into_iter().collect();
    plots.add(plot, times, &values);
    rec.send_columns(
        path,
        [TimeColumn::new_duration_secs(
            "sim_time",
            times.iter().copied(),
        )],
        rerun::Scalars::new(values).columns_of_unit_batches()?,
    )?;
    Ok(())
}

fn style(rec: &RecordingStream, path: &str, name: &str, color: rerun::Color) -> Result<()> {
    rec.log_static(
        path,
        &rerun::SeriesLines::new()
            .with_colors([color])
            .with_names([name])
            .with_widths([1.5f32]),
    )?;
    Ok(())
}

/// The plot of the perturbation torque, every joint; its series are `<plot>/joint<i>`.
pub(crate) const TAU_P_PLOT: &str = "plots/tau_p";

/// The plot of ||s||, every controller; its series are `<plot>/<controller>`.
pub(crate) const S_NORM_PLOT: &str = "plots/s_norm";

/// The plot of one quantity for joint `joint` (from 0), `plots/<quantity>/joint<i>`; its
/// series are `<plot>/<series>`.
pub(crate) fn joint_plot(quantity: &str, joint: usize) -> String {
    format!("plots/{quantity}/joint{}", joint + 1)
}

/// The plot of one quantity for one controller, `plots/<quantity>/<controller>`; its series
/// are `<plot>/joint<i>`.
pub(crate) fn controller_plot(quantity: &str, controller: &str) -> String {
    format!("plots/{quantity}/{controller}")
}

/// Logs one controller's series.
pub(crate) fn log_controller(
    rec: &RecordingStream,
    plots: &mut Plots,
    model: &Model,
    lambda_h: Option<f64>,
    run: &Run,
    index: usize,
) -> Result<()> {
    let r = &run.recording;
    let n = r.n;
    let name = run.controller.as_str();
    let color = palette::controller(index);
    let sym = run.sliding_symbol;
    // The samples after the transient, for the steady-state error plots.
    let after = r.t.partition_point(|&t| t < run.metrics.transient_end);
    for i in 0..n {
        let unit = position_scale(model, i);
        for (quantity, series) in [("q", &r.q), ("e", &r.e)] {
            let plot = joint_plot(quantity, i);
            let path = format!("{plot}/{name}");
            style(rec, &path, name, color)?;
            send_series(rec, plots, &plot, &path, &r.t, r.joint(series, i).map(unit))?;
        }
        if after > 0 && after < r.len() {
            let plot = joint_plot("e_steady", i);
            let path = format!("{plot}/{name}");
            style(rec, &path, name, color)?;
            send_series(
                rec,
                plots,
                &plot,
                &path,
                &r.t[after..],
                r.joint(&r.e, i).skip(after).map(unit),
            )?;
        }
        let joint = format!("joint{}", i + 1);
        let plot = controller_plot("s", name);
        let path = format!("{plot}/{joint}");
        style(rec, &path, &format!("{sym}{}", i + 1), palette::joint(i))?;
        send_series(rec, plots, &plot, &path, &r.t, r.joint(&r.s, i))?;
        // The torque's mean over the control samples each recorded sample stands for, and
        // under it their band (least and largest torque, control::Recording::tau_band), as
        // Fig. 4 draws it: chatter faster than the record rate shows as a band around its
        // mean, not as aliasing.
        let plot = controller_plot("tau", name);
        let path = format!("{plot}/{joint}");
        style(rec, &path, &format!("tau{} mean", i + 1), palette::joint(i))?;
        send_series(rec, plots, &plot, &path, &r.t, r.joint(&r.tau_band.mean, i))?;
        for (bound, series) in [("min", &r.tau_band.min), ("max", &r.tau_band.max)] {
            let band = format!("{path}/{bound}");
            rec.log_static(
                band.as_str(),
                &rerun::SeriesLines::new()
                    .with_colors([palette::faint(palette::joint(i))])
                    .with_names([format!("tau{} {bound}", i + 1)])
                    .with_widths([0.75f32]),
            )?;
            send_series(rec, plots, &plot, &band, &r.t, r.joint(series, i))?;
        }
    }
    let norm_path = format!("{S_NORM_PLOT}/{name}");
    style(rec, &norm_path, &format!("{name} ||{sym}||"), color)?;
    send_series(
        rec,
        plots,
        S_NORM_PLOT,
        &norm_path,
        &r.t,
        r.s.chunks_exact(n)
            .map(|s| s.iter().map(|x| x * x).sum::<f64>().sqrt()),
    )?;
    // V_s = s^T H(q) s / lambda_h of (15), with H of the model at the logged q; only when the
    // bounds were computed (the proposed law runs).
    let Some(lambda_h) = lambda_h else {
        return Ok(());
    };
    let mut data = Data::new(model);
    let mut v_s = Vec::with_capacity(r.len());
    for (q, s) in r.q.chunks_exact(n).zip(r.s.chunks_exact(n)) {
        let h = model.crba(&mut data, q)?;
        let mut v = 0.0;
        for a in 0..n {
            for b in 0..n {
                v += s[a] * h[(a, b)] * s[b];
            }
        }
        // On a log scale (rerun's plots have none: log10 is plotted), since V_s falls by
        // orders of magnitude within milliseconds and is a flat zero on a linear axis after.
        // Zero (s = 0 exactly) is drawn at the smallest positive f64.
        v_s.push((v / lambda_h).max(f64::MIN_POSITIVE).log10());
    }
    let v_path = controller_plot("V_s", name);
    style(rec, &v_path, &format!("{name} log10 V_s"), color)?;
    send_series(rec, plots, &v_path, &v_path, &r.t, v_s)?;
    Ok(())
}

/// Joint `i`'s position (rad or m) in its plot unit: degrees, or millimetres for a prismatic
/// joint.
fn position_scale(model: &Model, i: usize) -> impl Fn(f64) -> f64 + Copy {
    let kind = model
        .joints()
        .get(i)
        .map_or(dynamics::JointKind::Revolute, |j| j.kind);
    move |x| study::units::to_position_unit(kind, x)
}

/// Logs the series every controller shares: q_d and tau_p, from the longest run.
pub(crate) fn log_shared(
    rec: &RecordingStream,
    plots: &mut Plots,
    model: &Model,
    run: &Run,
) -> Result<()> {
    let r = &run.recording;
    for i in 0..r.n {
        let plot = joint_plot("q", i);
        let path = format!("{plot}/desired");
        style(rec, &path, "desired", palette::desired())?;
        send_series(
            rec,
            plots,
            &plot,
            &path,
            &r.t,
            r.joint(&r.q_d, i).map(position_scale(model, i)),
        )?;
        let path = format!("{TAU_P_PLOT}/joint{}", i + 1);
        style(rec, &path, &format!("tau_p{}", i + 1), palette::joint(i))?;
        send_series(rec, plots, TAU_P_PLOT, &path, &r.t, r.joint(&r.tau_p, i))?;
    }
    Ok(())
}
