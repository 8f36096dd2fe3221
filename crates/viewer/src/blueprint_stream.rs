//! A blueprint written as the archetypes it is made of, and sent with the recording.
//!
//! The SDK's blueprint builder (rerun 0.36.3) keeps a view's properties crate-private for time
//! series and 3D views, so neither a plot's y range (`ScalarAxis`), nor its legend's corner
//! (`PlotLegend`), nor the 3D camera (`EyeControls3D`) can be set through it. This writes what
//! the builder writes, with the same entity paths (`container/<id>`, `view/<id>` with its
//! `ViewContents` and one child per property, `viewport`, the three panels, all at time
//! `blueprint` = 0), plus the properties. The builder is not used beside it.

use anyhow::Result;
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, PanelBlueprint, TimePanelBlueprint, ViewBlueprint, ViewContents,
    ViewportBlueprint,
};
use rerun::external::re_sdk_types::blueprint::components::{
    AutoLayout, AutoViews, ColumnShare, ContainerKind, GridColumns, IncludedContent, PanelState,
    QueryExpression, RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::{AsComponents, RecordingStream, SerializedComponentBatch};

/// A container of the layout, or a view.
pub(crate) enum Node {
    Container(Container),
    View(View),
}

/// Views or containers side by side, above each other, in a grid or in tabs.
pub(crate) struct Container {
    kind: ContainerKind,
    name: Option<String>,
    children: Vec<Node>,
    column_shares: Vec<f32>,
    row_shares: Vec<f32>,
    grid_columns: Option<u32>,
}

impl Container {
    fn new(kind: ContainerKind, children: impl IntoIterator<Item = Node>) -> Self {
        Self {
            kind,
            name: None,
            children: children.into_iter().collect(),
            column_shares: Vec::new(),
            row_shares: Vec::new(),
            grid_columns: None,
        }
    }

    pub(crate) fn horizontal(children: impl IntoIterator<Item = Node>) -> Self {
        Self::new(ContainerKind::Horizontal, children)
    }

    pub(crate) fn vertical(children: impl IntoIterator<Item = Node>) -> Self {
        Self::new(ContainerKind::Vertical, children)
    }

    pub(crate) fn tabs(children: impl IntoIterator<Item = Node>) -> Self {
        Self::new(ContainerKind::Tabs, children)
    }

    /// A grid `columns` wide.
    pub(crate) fn grid(children: impl IntoIterator<Item = Node>, columns: usize) -> Self {
        Self {
            grid_columns: Some(columns.max(1) as u32),
            ..Self::new(ContainerKind::Grid, children)
        }
    }

    /// The name its tab shows.
    pub(crate) fn named(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    pub(crate) fn with_column_shares(mut self, shares: impl Into<Vec<f32>>) -> Self {
        self.column_shares = shares.into();
        self
    }

    pub(crate) fn with_row_shares(mut self, shares: impl Into<Vec<f32>>) -> Self {
        self.row_shares = shares.into();
        self
    }
}

impl From<Container> for Node {
    fn from(c: Container) -> Self {
        Self::Container(c)
    }
}

/// A view of the entities under `origin`, with its properties (`ScalarAxis`, `PlotLegend`,
/// `EyeControls3D`: each logged under the view's path by its archetype's name).
pub(crate) struct View {
    class: &'static str,
    name: String,
    origin: String,
    properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
}

impl View {
    fn new(class: &'static str, name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self {
            class,
            name: name.into(),
            origin: origin.into(),
            properties: Vec::new(),
        }
    }

    pub(crate) fn time_series(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("TimeSeries", name, origin)
    }

    pub(crate) fn spatial_3d(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("3D", name, origin)
    }

    pub(crate) fn text_log(name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::new("TextLog", name, origin)
    }

    /// Sets the property `name` (the archetype's short name, as the viewer reads it).
    pub(crate) fn with_property(mut self, name: &'static str, value: &dyn AsComponents) -> Self {
        self.properties.push((name, value.as_serialized_batches()));
        self
    }
}

impl From<View> for Node {
    fn from(v: View) -> Self {
        Self::View(v)
    }
}

/// Sends the layout `root` to `rec` as its active and default blueprint, with the blueprint,
/// selection and time panels collapsed and the time panel on `timeline`; views are made for
/// nothing else.
pub(crate) fn send(rec: &RecordingStream, root: Container, timeline: &str) -> Result<()> {
    let app = rec
        .store_info()
        .map_or_else(|| "smc_arm".into(), |info| info.application_id().clone());
    let (bp, storage) = rerun::RecordingStreamBuilder::new(app)
        .recording_id(rerun::external::re_log_types::RecordingId::random())
        .blueprint()
        .memory()?;
    // The viewer reads blueprint data at this time.
    bp.set_time_sequence("blueprint", 0);
    let mut next_id = 0;
    let (_, root_id) = log_node(&bp, &Node::Container(root), &mut next_id)?;
    bp.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(root_id.to_be_bytes().into()))
            .with_auto_layout(AutoLayout(false.into()))
            .with_auto_views(AutoViews(false.into())),
    )?;
    for panel in ["blueprint_panel", "selection_panel"] {
        bp.log(
            panel,
            &PanelBlueprint::new().with_state(PanelState::Collapsed),
        )?;
    }
    bp.log(
        "time_panel",
        &TimePanelBlueprint::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TimelineName(timeline.into())),
    )?;
    bp.flush_blocking()?;
    let msgs = storage.take();
    let blueprint_id = msgs
        .iter()
        .find_map(|m| match m {
            LogMsg::SetStoreInfo(info) => Some(info.info.store_id.clone()),
            _ => None,
        })
        .ok_or_else(|| anyhow::anyhow!("the blueprint stream wrote no store info"))?;
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

/// Ids are numbered in the order nodes are logged, as version-4 uuids (which the viewer
/// parses from the paths), so that one study always gives the same blueprint.
fn id(next: &mut u128) -> (String, u128) {
    *next += 1;
    let id = 0x4000_8000_0000_0000_0000u128 | *next;
    let hex = format!("{id:032x}");
    let text = format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    );
    (text, id)
}

/// Logs `node` and its children; returns its blueprint path and id.
fn log_node(bp: &RecordingStream, node: &Node, next: &mut u128) -> Result<(String, u128)> {
    match node {
        Node::View(v) => {
            let (text, id) = id(next);
            let path = format!("view/{text}");
            bp.log(
                format!("{path}/ViewContents"),
                &ViewContents::new([QueryExpression("$origin/**".into())]),
            )?;
            bp.log(
                path.as_str(),
                &ViewBlueprint::new(ViewClass(v.class.into()))
                    .with_display_name(v.name.as_str())
                    .with_space_origin(v.origin.as_str()),
            )?;
            for (name, batches) in &v.properties {
                bp.log_serialized_batches(
                    format!("{path}/{name}"),
                    false,
                    batches.iter().cloned(),
                )?;
            }
            Ok((path, id))
        }
        Node::Container(c) => {
            let children = c
                .children
                .iter()
                .map(|child| log_node(bp, child, next))
                .collect::<Result<Vec<_>>>()?;
            let (text, id) = id(next);
            let path = format!("container/{text}");
            let mut arch = ContainerBlueprint::new(c.kind).with_contents(
                children
                    .iter()
                    .map(|(p, _)| IncludedContent(p.as_str().into())),
            );
            if let Some(name) = &c.name {
                arch = arch.with_display_name(name.as_str());
            }
            if !c.column_shares.is_empty() {
                arch = arch.with_col_shares(c.column_shares.iter().map(|&s| ColumnShare(s.into())));
            }
            if !c.row_shares.is_empty() {
                arch = arch.with_row_shares(c.row_shares.iter().map(|&s| RowShare(s.into())));
            }
            if let Some(columns) = c.grid_columns {
                arch = arch.with_grid_columns(GridColumns(columns.into()));
            }
            bp.log(path.as_str(), &arch)?;
            Ok((path, id))
        }
    }
}
