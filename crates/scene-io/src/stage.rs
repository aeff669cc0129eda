//! The native way in: a [`StageSceneIndex`] serves a [`Scene`] as a scene index at a current
//! time, as UsdImaging's stage scene index does. `xform`, `visibility`, `purpose`,
//! `materialBindings`, `extent`, `mesh`, `primvars` (points and every stored primvar), `camera`,
//! `light` and `material` are data sources over the store; the matrix and visibility are read at the current time plus the shutter offset.
//! [`StageSceneIndex::set_time`] dirties exactly the `xform` and `visibility` locators of the
//! prims whose values are time-sampled, and nothing else.

use glam::DMat4;
use hydra_core::data_source::retained::{RetainedContainer, RetainedSampled};
use hydra_core::data_source::{
    ContainerHandle, DataSource, SampleTimes, SampledDataSource, SampledHandle,
};
use hydra_core::locator::Locator;
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::scene_index::{
    DirtiedEntry, NoticeSender, Prim, PrimEntry, RetainedSceneIndex, SceneIndex,
};
use hydra_core::schema::{
    ExtentSchema, MaterialBindingSchema, MaterialBindingsSchema, MaterialSchema, MeshSchema,
    MeshTopologySchema, PrimvarSchema, PrimvarsSchema, PurposeSchema, VisibilitySchema,
    XformSchema,
};
use hydra_core::sync::{Arc, RwLock, read, write};
use hydra_core::tokens::tokens;
use hydra_core::value::{Value, ValueKind};

use crate::scene::{Local, Sampled, Scene, ScenePrim};

/// The stage's current time, shared by its data sources.
#[derive(Default)]
struct Clock {
    time: RwLock<f64>,
}

impl Clock {
    fn now(&self) -> f64 {
        *read(&self.time)
    }
}

/// One prim's time-sampled value in the store, read at the current time plus the shutter
/// offset (the offset widened to f64 before the addition, as UsdImaging does). It reads the
/// store in place: nothing is copied per prim.
struct AtTime<T: 'static> {
    clock: Arc<Clock>,
    scene: Arc<Scene>,
    index: usize,
    values: fn(&ScenePrim) -> Option<&Sampled<T>>,
    wrap: fn(T) -> Value,
    kind: ValueKind,
}

impl<T: Clone + Send + Sync + 'static> AtTime<T> {
    fn values(&self) -> Option<&Sampled<T>> {
        (self.values)(&self.scene.prims()[self.index])
    }
}

impl<T: Clone + Send + Sync + 'static> SampledDataSource for AtTime<T> {
    fn value(&self, shutter_offset: f32) -> Value {
        let time = self.clock.now() + f64::from(shutter_offset);
        self.values()
            .and_then(|values| values.at(time))
            .map_or(Value::Empty, self.wrap)
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(self.kind)
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        let values = self.values().filter(|values| values.is_varying())?;
        offsets_within(values.times(), self.clock.now(), start, end)
    }
}

/// A prim's local matrix at the current time plus the shutter offset, evaluated from its ops
/// (or matrices) in the store on each read.
struct LocalAtTime {
    clock: Arc<Clock>,
    scene: Arc<Scene>,
    index: usize,
}

impl LocalAtTime {
    fn local(&self) -> Option<&Local> {
        self.scene.prims()[self.index].local.as_ref()
    }
}

impl SampledDataSource for LocalAtTime {
    fn value(&self, shutter_offset: f32) -> Value {
        let time = self.clock.now() + f64::from(shutter_offset);
        self.local()
            .and_then(|local| local.at(time))
            .map_or(Value::Empty, Value::Matrix4d)
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Matrix4d)
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        let local = self.local().filter(|local| local.is_varying())?;
        offsets_within(local.times(), self.clock.now(), start, end)
    }
}

/// The sample `times` as shutter offsets from `now` within `[start, end]`; none if empty.
fn offsets_within(times: Vec<f64>, now: f64, start: f32, end: f32) -> Option<SampleTimes> {
    let offsets: SampleTimes = times
        .into_iter()
        .map(|t| (t - now) as f32)
        .filter(|offset| (start..=end).contains(offset))
        .collect();
    (!offsets.is_empty()).then_some(offsets)
}

fn prim_data(scene: &Arc<Scene>, index: usize, clock: &Arc<Clock>) -> ContainerHandle {
    let t = tokens();
    let prim = &scene.prims()[index];
    let mut entries: Vec<(hydra_core::token::Token, DataSource)> = Vec::new();
    if prim.local.is_some() {
        let matrix: SampledHandle = Arc::new(LocalAtTime {
            clock: clock.clone(),
            scene: scene.clone(),
            index,
        });
        let xform = XformSchema::builder()
            .matrix(matrix)
            .reset_xform_stack(prim.reset_xform_stack)
            .build();
        entries.push((t.xform, DataSource::Container(xform)));
    }
    if prim.visibility.is_some() {
        let visible: SampledHandle = Arc::new(AtTime {
            clock: clock.clone(),
            scene: scene.clone(),
            index,
            values: |prim: &ScenePrim| prim.visibility.as_ref(),
            wrap: Value::Bool,
            kind: ValueKind::Bool,
        });
        entries.push((
            t.visibility,
            VisibilitySchema::builder()
                .visibility(visible)
                .build()
                .into(),
        ));
    }
    if let Some(purpose) = prim.purpose {
        entries.push((
            t.purpose,
            PurposeSchema::builder().purpose(purpose).build().into(),
        ));
    }
    if !prim.bindings.is_empty() {
        let mut builder = MaterialBindingsSchema::builder();
        for binding in &prim.bindings {
            let mut schema = MaterialBindingSchema::builder().path(binding.target.clone());
            if binding.stronger_than_descendants {
                schema = schema.binding_strength(t.stronger_than_descendants);
            }
            builder = builder.binding(binding.purpose, schema.build());
        }
        entries.push((t.material_bindings, DataSource::Container(builder.build())));
    }
    if let Some((min, max)) = prim.extent {
        entries.push((
            t.extent,
            ExtentSchema::builder().min(min).max(max).build().into(),
        ));
    }
    if let Some(mesh) = &prim.mesh {
        entries.push((
            t.mesh,
            MeshSchema::builder()
                .topology(
                    MeshTopologySchema::builder()
                        .face_vertex_counts(mesh.face_vertex_counts.clone())
                        .face_vertex_indices(mesh.face_vertex_indices.clone())
                        .orientation(mesh.orientation)
                        .build(),
                )
                .subdivision_scheme(mesh.subdivision_scheme)
                .double_sided(mesh.double_sided)
                .build()
                .into(),
        ));
    }
    if prim.mesh.is_some() || !prim.primvars.is_empty() {
        entries.push((t.primvars, primvars(prim).into()));
    }
    if !prim.params.is_empty() {
        let params = RetainedContainer::handle(
            prim.params
                .iter()
                .map(|(name, value)| (*name, RetainedSampled::data_source(value.clone()))),
        );
        let kind = if prim.ty == t.camera {
            t.camera
        } else {
            t.light
        };
        entries.push((kind, DataSource::Container(params)));
    }
    if let Some(network) = &prim.network {
        entries.push((
            t.material,
            DataSource::Container(MaterialSchema::from_network(Some(network))),
        ));
    }
    RetainedContainer::handle(entries)
}

/// The `primvars` container: the mesh's points, then the stored primvars (indexed ones as
/// values plus indices).
fn primvars(prim: &ScenePrim) -> ContainerHandle {
    let t = tokens();
    let mut builder = PrimvarsSchema::builder();
    if let Some(mesh) = &prim.mesh {
        builder = builder.primvar(
            t.points,
            PrimvarSchema::builder()
                .primvar_value(RetainedSampled::handle(Value::Vec3fArray(
                    mesh.points.clone(),
                )))
                .interpolation(t.vertex)
                .role(t.point)
                .build(),
        );
    }
    for primvar in &prim.primvars {
        let value = RetainedSampled::handle(primvar.value.clone());
        let schema = PrimvarSchema::builder()
            .interpolation(primvar.interpolation)
            .role(primvar.role);
        let schema = match &primvar.indices {
            Some(indices) => schema.indexed_primvar_value(value).indices(indices.clone()),
            None => schema.primvar_value(value),
        };
        builder = builder.primvar(primvar.name, schema.build());
    }
    builder.build()
}

/// A scene served natively at a current time; see the module docs.
pub struct StageSceneIndex {
    scene: Arc<Scene>,
    clock: Arc<Clock>,
    retained: Arc<RetainedSceneIndex>,
}

impl StageSceneIndex {
    /// Serves `scene` at `time`.
    pub fn new(scene: Arc<Scene>, time: f64) -> Arc<StageSceneIndex> {
        let clock = Arc::new(Clock {
            time: RwLock::new(time),
        });
        let retained = RetainedSceneIndex::new();
        retained.add_prims(
            scene
                .prims()
                .iter()
                .enumerate()
                .map(|(index, prim)| {
                    PrimEntry::new(
                        prim.path.clone(),
                        prim.ty,
                        Some(prim_data(&scene, index, &clock)),
                    )
                })
                .collect(),
        );
        Arc::new(StageSceneIndex {
            scene,
            clock,
            retained,
        })
    }

    /// The current time.
    pub fn time(&self) -> f64 {
        self.clock.now()
    }

    /// Moves to `time` and dirties the `xform` and `visibility` of the prims that are
    /// time-sampled (no notice when the time does not change).
    pub fn set_time(&self, time: f64) {
        {
            let mut now = write(&self.clock.time);
            if *now == time {
                return;
            }
            *now = time;
        }
        let t = tokens();
        let entries: Vec<DirtiedEntry> = self
            .scene
            .prims()
            .iter()
            .filter_map(|prim| {
                let mut locators = LocatorSet::new();
                if prim.local.as_ref().is_some_and(Local::is_varying) {
                    locators.insert(Locator::from_token(t.xform));
                }
                if prim.visibility.as_ref().is_some_and(Sampled::is_varying) {
                    locators.insert(Locator::from_token(t.visibility));
                }
                (!locators.is_empty()).then(|| DirtiedEntry {
                    path: prim.path.clone(),
                    locators,
                })
            })
            .collect();
        // Every path is held: the store and the retained scene index hold the same prims.
        let _ = self.retained.dirty_prims(entries);
    }

    /// The scene it serves.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }
}

impl SceneIndex for StageSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        self.retained.prim(path)
    }

    fn child_prim_names(&self, path: &Path) -> hydra_core::data_source::Names {
        self.retained.child_prim_names(path)
    }

    fn notice_sender(&self) -> &NoticeSender {
        self.retained.notice_sender()
    }
}

/// The world matrix of `prim` read back through a scene index (flattened or not).
pub fn read_matrix(data: &ContainerHandle, offset: f32) -> Option<DMat4> {
    XformSchema::from_prim(data)?.matrix()?.value(offset).ok()
}
