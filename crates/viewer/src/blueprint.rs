//! The layout: the 3D view and the event log beside grouped plots, readable without clicking.

use dynamics::{JointKind, Model};
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel, Spatial3DView,
    Tabs, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

/// The blueprint for `model`'s joints and the runs of `controllers` (in logging order) on
/// `plant` (named in the 3D view's title, not in every arm's label), with
/// the steady-state window from `transient_end` (s) and V_s when `v_s` (it is logged only when
/// the proposed law runs). Each joint's plots name its unit: deg, or mm for a prismatic joint.
pub(crate) fn blueprint(
    model: &Model,
    controllers: &[&str],
    plant: &str,
    transient_end: f64,
    v_s: bool,
) -> Blueprint {
    let n = model.dof();
    let kinds = study::units::joint_kinds(model);
    let unit = |i: usize| {
        study::units::position_unit(kinds.get(i - 1).copied().unwrap_or(JointKind::Revolute))
    };
    // Per joint, every controller in one plot: a row per quantity for up to 4 joints, a tab per
    // quantity (a square-ish grid of joints) beyond, so that no plot is a sliver.
    let per_joint_quantities = [
        ("q", "q{i} and q_d{i} [{unit}]".to_string(), "q and q_d"),
        ("e", "e{i} [{unit}]".to_string(), "e"),
        (
            "e_steady",
            format!("e{{i}} after t = {transient_end} s [{{unit}}]"),
            "e after the transient",
        ),
    ];
    let joint_views = |quantity: &str, title: &str| -> Vec<ContainerLike> {
        (1..=n)
            .map(|i| {
                let title = title
                    .replace("{i}", &i.to_string())
                    .replace("{unit}", unit(i));
                TimeSeriesView::new(title)
                    .with_origin(format!("/plots/{quantity}/joint{i}"))
                    .into()
            })
            .collect()
    };
    let per_joint: ContainerLike = if n <= 4 {
        let views: Vec<ContainerLike> = per_joint_quantities
            .iter()
            .flat_map(|(q, title, _)| joint_views(q, title))
            .collect();
        Grid::new(views).with_grid_columns(n.max(1) as u32).into()
    } else {
        let columns = (n as f64).sqrt().ceil() as u32;
        Tabs::new(per_joint_quantities.iter().map(|(q, title, tab)| {
            Grid::new(joint_views(q, title))
                .with_name(*tab)
                .with_grid_columns(columns)
                .into()
        }))
        .into()
    };
    // Per controller, every joint in one plot: each scaled to its own law. A row per quantity
    // for up to 3 controllers, a tab per quantity beyond.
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
        ("s", format!("{{c}}: s / sigma [{rate}]"), "s / sigma"),
        (
            "tau",
            format!("{{c}}: tau, faint: min/max between recorded samples [{effort}]"),
            "tau",
        ),
    ];
    if v_s {
        quantities.push(("V_s", "{c}: log10 V_s of (15)".to_string(), "V_s"));
    }
    let controller_views = |quantity: &str, title: &str| -> Vec<ContainerLike> {
        controllers
            .iter()
            .map(|c| {
                TimeSeriesView::new(title.replace("{c}", c))
                    .with_origin(format!("/plots/{quantity}/{c}"))
                    .into()
            })
            .collect()
    };
    let k = controllers.len().max(1);
    let per_controller: ContainerLike = if k <= 3 {
        let views: Vec<ContainerLike> = quantities
            .iter()
            .flat_map(|(q, title, _)| controller_views(q, title))
            .collect();
        Grid::new(views).with_grid_columns(k as u32).into()
    } else {
        let columns = (k as f64).sqrt().ceil() as u32;
        Tabs::new(quantities.iter().map(|(q, title, tab)| {
            Grid::new(controller_views(q, title))
                .with_name(*tab)
                .with_grid_columns(columns)
                .into()
        }))
        .into()
    };
    let shared = Horizontal::new([
        TimeSeriesView::new(format!("perturbation tau_p [{effort}]"))
            .with_origin("/plots/tau_p")
            .into(),
        TimeSeriesView::new(format!("||s|| / ||sigma|| [{rate}]"))
            .with_origin("/plots/s_norm")
            .into(),
    ]);
    let plots = Vertical::new([per_joint, per_controller, shared.into()]).with_row_shares([
        3.0,
        2.0 + v_s as u8 as f32 * 0.7,
        1.0,
    ]);
    let left = Vertical::new([
        Spatial3DView::new(format!("arms on the {plant} plant (ghost: desired pose)"))
            .with_origin("/world")
            .into(),
        TextLogView::new("events").with_origin("/events").into(),
    ])
    .with_row_shares([3.0, 1.2]);
    Blueprint::new(Horizontal::new([left.into(), plots.into()]).with_column_shares([2.0, 3.2]))
        .with_time_panel(
            TimePanel::new()
                .with_timeline("sim_time")
                .with_state(PanelState::Collapsed),
        )
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_auto_views(false)
}
