//! The layout: the 3D view and the event log beside grouped plots, readable without clicking.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel, Spatial3DView,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};

/// The blueprint for `n` joints.
pub(crate) fn blueprint(n: usize) -> Blueprint {
    let mut plots: Vec<ContainerLike> = Vec::new();
    for (quantity, title) in [
        ("q", "q{i} and q_d{i} [deg]"),
        ("e", "e{i} [deg]"),
        ("s", "s{i} / sigma{i} [rad/s]"),
        ("tau", "tau{i} [N m]"),
    ] {
        for i in 1..=n {
            let name = title.replace("{i}", &i.to_string());
            plots.push(
                TimeSeriesView::new(name)
                    .with_origin(format!("/plots/{quantity}/joint{i}"))
                    .into(),
            );
        }
    }
    plots.push(
        TimeSeriesView::new("perturbation tau_p [N m]")
            .with_origin("/plots/tau_p")
            .into(),
    );
    plots.push(
        TimeSeriesView::new("||s|| / ||sigma|| [rad/s]")
            .with_origin("/plots/s_norm")
            .into(),
    );
    plots.push(
        TimeSeriesView::new("V_s of (15)")
            .with_origin("/plots/V_s")
            .into(),
    );
    let left = Vertical::new([
        Spatial3DView::new("arms (ghost: desired pose)")
            .with_origin("/world")
            .into(),
        TextLogView::new("events").with_origin("/events").into(),
    ])
    .with_row_shares([3.0, 1.2]);
    let grid = Grid::new(plots).with_grid_columns(n.max(1) as u32);
    Blueprint::new(Horizontal::new([left.into(), grid.into()]).with_column_shares([2.0, 3.2]))
        .with_time_panel(
            TimePanel::new()
                .with_timeline("sim_time")
                .with_state(PanelState::Collapsed),
        )
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_auto_views(false)
}
