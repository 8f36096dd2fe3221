//! The layout: the 3D view and the event log beside grouped plots, readable without clicking.

use dynamics::{JointKind, Model};
use rerun::external::re_sdk_types::blueprint::archetypes::{EyeControls3D, PlotLegend, ScalarAxis};

use crate::blueprint_stream::{Container, Node, View};
use crate::log_series::{S_NORM_PLOT, TAU_P_PLOT, controller_plot, joint_plot};
use crate::plot_frame::Plots;

/// Where the 3D view's eye is and what it looks at (m, world frame, z up).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Eye {
    pub(crate) position: [f32; 3],
    pub(crate) look_target: [f32; 3],
}

/// A time series view of `origin`, framed by `plots` ([`crate::plot_frame`]): its legend in
/// the emptiest corner, and with `steady` its y range after the transient when the transient
/// dwarfs the rest, which its title then says.
fn plot(
    plots: &Plots,
    title: String,
    origin: String,
    entries: usize,
    steady: bool,
    transient_end: f64,
) -> Node {
    let frame = plots.frame(&origin, entries, steady);
    let title = match frame.y_range {
        Some(_) => format!("{title}, zoomed to t > {transient_end} s"),
        None => title,
    };
    let mut view = View::time_series(title, format!("/{origin}"))
        .with_property("PlotLegend", &PlotLegend::new().with_corner(frame.legend));
    if let Some(range) = frame.y_range {
        view = view.with_property("ScalarAxis", &ScalarAxis::new().with_range(range));
    }
    view.into()
}

/// The blueprint for `model`'s joints and the runs of `controllers` (in logging order) on
/// `plant` (named in the 3D view's title, not in every arm's label), with the steady-state
/// window from `transient_end` (s), V_s when `v_s` (it is logged only when the proposed law
/// runs), the plots framed by what `plots` holds and the 3D view opening at `eye`. Each
/// joint's plots name its unit: deg, or mm for a prismatic joint.
pub(crate) fn blueprint(
    model: &Model,
    controllers: &[&str],
    plant: &str,
    transient_end: f64,
    v_s: bool,
    plots: &Plots,
    eye: Eye,
) -> Container {
    let n = model.dof();
    let k = controllers.len().max(1);
    let kinds = study::units::joint_kinds(model);
    let unit = |i: usize| {
        study::units::position_unit(kinds.get(i - 1).copied().unwrap_or(JointKind::Revolute))
    };
    let plot = |title: String, origin: String, entries: usize, steady: bool| {
        plot(plots, title, origin, entries, steady, transient_end)
    };
    // Per joint, every controller in one plot (and the desired position in q's).
    let per_joint_quantities = [
        (
            "q",
            "q{i} and q_d{i} [{unit}]".to_string(),
            "q and q_d",
            k + 1,
        ),
        ("e", "e{i} [{unit}]".to_string(), "e", k),
        (
            "e_steady",
            format!("e{{i}} after t = {transient_end} s [{{unit}}]"),
            "e after the transient",
            k,
        ),
    ];
    let joint_view = |quantity: &str, title: &str, entries: usize, i: usize| {
        let title = title
            .replace("{i}", &i.to_string())
            .replace("{unit}", unit(i));
        plot(title, joint_plot(quantity, i - 1), entries, false)
    };
    // A row per quantity for up to 4 joints; a tab per quantity (a grid of joints) up to 9, so
    // that no plot is a sliver; beyond, a tab per joint (the joint selector) with
    // its quantities above each other.
    let per_joint: Node = if n <= 4 {
        let views = per_joint_quantities
            .iter()
            .flat_map(|(q, title, _, entries)| (1..=n).map(|i| joint_view(q, title, *entries, i)));
        Container::grid(views.collect::<Vec<_>>(), n).into()
    } else if n <= 9 {
        // Two rows up to 8 joints (a plot tall enough for its legend), three for 9.
        let columns = if n <= 8 { n.div_ceil(2) } else { 3 };
        Container::tabs(per_joint_quantities.iter().map(|(q, title, tab, entries)| {
            let views = (1..=n).map(|i| joint_view(q, title, *entries, i));
            Container::grid(views.collect::<Vec<_>>(), columns)
                .named(*tab)
                .into()
        }))
        .into()
    } else {
        Container::tabs((1..=n).map(|i| {
            let views = per_joint_quantities
                .iter()
                .map(|(q, title, _, entries)| joint_view(q, title, *entries, i));
            Container::vertical(views.collect::<Vec<_>>())
                .named(format!("joint {i}"))
                .into()
        }))
        .into()
    };
    // Per controller, every joint in one plot: each scaled to its own law. A row per quantity
    // for up to 3 controllers of up to 4 joints; beyond, a tab per quantity, so that a plot is
    // tall enough for its legend to list every joint.
    let prismatic = kinds.contains(&JointKind::Prismatic);
    let (rate, effort) = if prismatic {
        (
            "rad/s; m/s for a prismatic joint",
            "N m; N for a prismatic joint",
        )
    } else {
        ("rad/s", "N m")
    };
    let mut quantities = vec![
        (
            "s",
            format!("{{c}}: s / sigma [{rate}]"),
            "s / sigma",
            n,
            true,
        ),
        (
            "tau",
            format!("{{c}}: tau mean, faint: min/max band [{effort}]"),
            "tau",
            3 * n,
            true,
        ),
    ];
    if v_s {
        quantities.push(("V_s", "{c}: log10 V_s of (15)".to_string(), "V_s", 1, false));
    }
    let controller_views = |quantity: &str, title: &str, entries: usize, steady: bool| {
        controllers
            .iter()
            .map(|c| {
                plot(
                    title.replace("{c}", c),
                    controller_plot(quantity, c),
                    entries,
                    steady,
                )
            })
            .collect::<Vec<_>>()
    };
    let per_controller: Node = if k <= 3 && n <= 4 {
        let views = quantities
            .iter()
            .flat_map(|(q, title, _, entries, steady)| {
                controller_views(q, title, *entries, *steady)
            });
        Container::grid(views.collect::<Vec<_>>(), k).into()
    } else {
        let columns = if k <= 3 {
            k
        } else {
            (k as f64).sqrt().ceil() as usize
        };
        Container::tabs(quantities.iter().map(|(q, title, tab, entries, steady)| {
            Container::grid(controller_views(q, title, *entries, *steady), columns)
                .named(*tab)
                .into()
        }))
        .into()
    };
    let shared = Container::horizontal([
        plot(
            format!("perturbation tau_p [{effort}]"),
            TAU_P_PLOT.into(),
            n,
            false,
        ),
        plot(
            format!("||s|| / ||sigma|| [{rate}]"),
            S_NORM_PLOT.into(),
            k,
            true,
        ),
    ]);
    let plots = Container::vertical([per_joint, per_controller, shared.into()]).with_row_shares([
        3.0,
        2.0 + v_s as u8 as f32 * 0.7,
        1.0,
    ]);
    let scene = View::spatial_3d(
        format!("arms on the {plant} plant (ghost: desired pose)"),
        "/world",
    )
    .with_property(
        "EyeControls3D",
        &EyeControls3D::new()
            .with_position(eye.position)
            .with_look_target(eye.look_target)
            .with_eye_up([0.0, 0.0, 1.0]),
    );
    let left = Container::vertical([scene.into(), View::text_log("events", "/events").into()])
        .with_row_shares([3.0, 1.2]);
    Container::horizontal([left.into(), plots.into()]).with_column_shares([2.0, 3.2])
}
