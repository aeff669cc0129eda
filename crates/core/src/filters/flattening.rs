//! The flattening scene index: inherited data resolved down the hierarchy.
//!
//! Each prim's data is its input data with five names replaced by their flattened form:
//!
//! | name | flattened value |
//! |---|---|
//! | `xform` | world matrix: `world = parent_world * local` (glam order, = USD's `local * parent`); `resetXformStack` on the prim uses the local matrix alone; a prim with no local matrix takes its parent's world; a prim whose ancestors hold no matrix keeps its local matrix *unmultiplied* (as USD's `XformCache`, so `inf`/`NaN` entries are not smeared by a multiplication with identity). The result has `resetXformStack = true`, so it is never flattened twice. |
//! | `visibility` | invisible if the prim or any ancestor says `false`, else visible. This is USD's rule; Hydra's "own opinion wins" would let a `true` child show under an invisible parent, which USD never does (`true` means `inherited`). |
//! | `purpose` | own opinion, else the parent's, else `geometry` |
//! | `primvars` | own primvars, plus the **constant** primvars of ancestors that the prim does not define itself |
//! | `materialBindings` | per purpose key, USD's resolution: the nearest binding up the hierarchy, unless an ancestor's binding is `strongerThanDescendants` (the topmost such wins). Purposes fall back to the all-purpose key `""` in the consumer ([`MaterialBindingsSchema::resolved_binding`]). A binding whose target is not a material stays as authored (USD reports no material for it; a renderer finds no such sprim). |
//!
//! # Precision
//!
//! [`Precision::F64`] (the default) composes in double precision and is bit-identical to USD given
//! USD's local matrices. [`Precision::F32`] composes in single precision (a measured speed and
//! accuracy trade) and widens the result, so consumers always read a `DMat4`. Measured against
//! USD on the reference scenes (`tests/flattening_oracle.rs`, largest entry error over largest
//! reference entry, per matrix): 1000-deep chain 1.5e-6, time-sampled scene 7.1e-8, shading
//! scene 0 (no transforms), extreme scene 1.0 (a 1e8 translation cancelled to 1e-3 loses every
//! digit in single precision; USD's double result keeps it). Compose in f64 and cast late
//! (camera-relative) where that matters.
//!
//! # Laziness, caching, invalidation
//!
//! Nothing is computed until a value is read. A flattened prim always lists the five names
//! (as Hydra's flattening does), and handing out their containers and fields computes nothing:
//! `xform`, `visibility` and `purpose` compute when a value is read, `primvars` and
//! `materialBindings` when their names or children are asked (which primvars and bindings a
//! prim has depends on its ancestors' values); a prim that inherits none gets an empty
//! container. Results are cached per prim and name, for shutter offset 0 (other offsets are
//! computed on each read, walking the ancestors). A read walks up only to the nearest cached
//! ancestor, in a loop: any depth is fine.
//!
//! A dirtied `xform`, `visibility`, `purpose`, `primvars` or `materialBindings` on a prim
//! forwards the input entry and adds one Dirtied entry for each **cached** descendant whose
//! flattened value depends on it (a descendant that never computed the name, or whose chain
//! stopped below the prim, is not visited): the cost follows what was cached under the prim, not
//! the scene. Added (resync) dirties every flattened name on the cached subtree; Removed drops
//! it. Renames are forwarded as Removed then Added.
//!
//! Reads may run on any thread, concurrently with each other. A read that races with a notice
//! may return the old value, but never caches it past the notice: `prim()` reads an epoch
//! counter *before* it gets the input data, every value computed from that data is stored only
//! if the epoch is unchanged, and a notice bumps the epoch while it holds the cache's write
//! lock, so no store can fall between the bump and the invalidation. A handle kept across a
//! notice still answers (from its own input data) but caches nothing.
//!
//! [`MaterialBindingsSchema::resolved_binding`]: crate::schema::MaterialBindingsSchema::resolved_binding

use glam::DMat4;
use rustc_hash::FxHashMap;
use smallvec::SmallVec;

use crate::data_source::retained::{RetainedContainer, RetainedSampled};
use crate::data_source::{
    ContainerDataSource, ContainerHandle, DataSource, Names, SampleTimes, SampledDataSource,
    SampledHandle, TypedSampled, merged_sample_times, walk,
};
use crate::locator::Locator;
use crate::locator_set::LocatorSet;
use crate::path::Path;
use crate::scene_index::filter_input::FilterInput;
use crate::scene_index::notice::{self, AddedEntry, DirtiedEntry, RemovedEntry};
use crate::scene_index::{NoticeSender, Prim, SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::schema::XformSchema;
use crate::sync::{
    Arc, AtomicU64, LazyLock, Mutex, OnceLock, Ordering, RwLock, RwLockWriteGuard, Weak, lock,
    read, write,
};
use crate::token::Token;
use crate::tokens::tokens;
use crate::value::{Value, ValueKind};

/// How world matrices are composed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// Double precision: bit-identical to USD.
    #[default]
    F64,
    /// Single precision, widened to `DMat4` on output.
    F32,
}

/// The flattened names, in the order they are checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Name {
    Xform,
    Visibility,
    Purpose,
    Primvars,
    MaterialBindings,
}

const NAMES: [Name; 5] = [
    Name::Xform,
    Name::Visibility,
    Name::Purpose,
    Name::Primvars,
    Name::MaterialBindings,
];

impl Name {
    fn token(self) -> Token {
        let t = tokens();
        match self {
            Name::Xform => t.xform,
            Name::Visibility => t.visibility,
            Name::Purpose => t.purpose,
            Name::Primvars => t.primvars,
            Name::MaterialBindings => t.material_bindings,
        }
    }

    fn from_token(token: Token) -> Option<Name> {
        NAMES.into_iter().find(|name| name.token() == token)
    }
}

/// The prims of one walk up the hierarchy, nearest first (or, computed, farthest first): a
/// handful in the common case, so they stay on the stack.
type Walk<T> = SmallVec<[(Path, T); 4]>;

/// One resolved binding: purpose key, material path, strongerThanDescendants.
type Binding = (Token, Path, bool);

/// Named primvar containers, as passed from a prim to its children.
type InheritedPrimvars = Arc<[(Token, DataSource)]>;

#[derive(Default)]
struct Entry {
    /// World matrix at offset 0 (`None`: no matrix anywhere up the chain) and the handed-out
    /// `xform` container.
    xform: Option<Arc<FlattenedXform>>,
    /// The other names, boxed: the cache is one entry per read prim (and its ancestors), and a
    /// small entry keeps the table compact for the common transform-only reader.
    others: Option<Box<Others>>,
    /// Registered children: every cached path's ancestors are registered, so a cached subtree
    /// can be walked without asking the input.
    children: Vec<Path>,
}

#[derive(Default)]
struct Others {
    visibility: Option<(bool, DataSource)>,
    purpose: Option<(Token, DataSource)>,
    /// Constant primvars this prim passes to its children, and the handed-out container.
    primvars: Option<(InheritedPrimvars, Option<DataSource>)>,
    bindings: Option<(Arc<[Binding]>, Option<DataSource>)>,
}

impl Entry {
    fn has(&self, name: Name) -> bool {
        let others = self.others();
        match name {
            Name::Xform => self.xform.is_some(),
            Name::Visibility => others.is_some_and(|o| o.visibility.is_some()),
            Name::Purpose => others.is_some_and(|o| o.purpose.is_some()),
            Name::Primvars => others.is_some_and(|o| o.primvars.is_some()),
            Name::MaterialBindings => others.is_some_and(|o| o.bindings.is_some()),
        }
    }

    fn clear(&mut self, name: Name) -> bool {
        let had = self.has(name);
        match (name, self.others.as_deref_mut()) {
            (Name::Xform, _) => self.xform = None,
            (Name::Visibility, Some(others)) => others.visibility = None,
            (Name::Purpose, Some(others)) => others.purpose = None,
            (Name::Primvars, Some(others)) => others.primvars = None,
            (Name::MaterialBindings, Some(others)) => others.bindings = None,
            (_, None) => {}
        }
        had
    }

    fn others(&self) -> Option<&Others> {
        self.others.as_deref()
    }

    fn others_mut(&mut self) -> &mut Others {
        self.others.get_or_insert_with(Box::default)
    }
}

#[derive(Default)]
struct Cache {
    entries: FxHashMap<Path, Entry>,
}

impl Cache {
    /// The entry for `path`, created (and registered with its ancestors) if missing.
    fn entry_mut(&mut self, path: &Path) -> &mut Entry {
        if !self.entries.contains_key(path) {
            let mut child = path.clone();
            while let Some(parent) = child.parent() {
                match self.entries.entry(parent) {
                    std::collections::hash_map::Entry::Occupied(known) => {
                        known.into_mut().children.push(child);
                        break;
                    }
                    std::collections::hash_map::Entry::Vacant(missing) => {
                        let parent = missing.key().clone();
                        missing.insert(Entry {
                            children: vec![child],
                            ..Entry::default()
                        });
                        child = parent;
                    }
                }
            }
        }
        self.entries.entry(path.clone()).or_default()
    }

    /// Removes the cached subtree at `path` (the root clears everything).
    fn remove_subtree(&mut self, path: &Path) {
        if path.is_root() {
            self.entries.clear();
            return;
        }
        let Some(top) = self.entries.remove(path) else {
            return;
        };
        if let Some(parent) = path
            .parent()
            .and_then(|parent| self.entries.get_mut(&parent))
        {
            parent.children.retain(|child| child != path);
        }
        let mut stack: Vec<Entry> = vec![top];
        while let Some(entry) = stack.pop() {
            stack.extend(
                entry
                    .children
                    .iter()
                    .filter_map(|child| self.entries.remove(child)),
            );
        }
    }

    /// Clears `names` on the cached subtree below `path` (not on `path` itself), descending
    /// only through prims that had one of the names cached, and returns the dirtied entries.
    fn invalidate_descendants(&mut self, path: &Path, names: &[Name], out: &mut Vec<DirtiedEntry>) {
        let Some(entry) = self.entries.get(path) else {
            return;
        };
        let mut stack: Vec<Path> = entry.children.clone();
        while let Some(current) = stack.pop() {
            let Some(entry) = self.entries.get_mut(&current) else {
                continue;
            };
            let mut locators = LocatorSet::new();
            for &name in names {
                if entry.clear(name) {
                    locators.insert(Locator::from_token(name.token()));
                }
            }
            if locators.is_empty() {
                continue;
            }
            stack.extend(entry.children.iter().cloned());
            out.push(DirtiedEntry {
                path: current,
                locators,
            });
        }
    }
}

/// What the flattened xforms share with the flattening: its input, and its epoch.
struct Source {
    input: SceneIndexHandle,
    /// Bumped by every invalidation; a computation started before a bump does not cache (the
    /// flattened xforms cache their other shutter offsets by it too).
    epoch: AtomicU64,
}

struct Inner {
    source: Arc<Source>,
    precision: Precision,
    cache: RwLock<Cache>,
    /// One flattened `materialBindings` container per distinct set of resolved bindings,
    /// shared by every prim that resolves to it (bounded by the distinct sets seen; never
    /// invalidated, since a container holds nothing but its bindings).
    bindings: RwLock<FxHashMap<Arc<[Binding]>, DataSource>>,
}

/// The local transform opinion of one prim.
struct LocalXform {
    matrix: Option<TypedSampled<DMat4>>,
    reset: bool,
}

fn local_xform(input: &dyn SceneIndex, path: &Path) -> LocalXform {
    local_xform_of(input.prim(path).data.as_ref())
}

fn local_xform_of(data: Option<&ContainerHandle>) -> LocalXform {
    let schema = data.and_then(XformSchema::from_prim);
    let matrix = schema.as_ref().and_then(XformSchema::matrix);
    let reset = schema
        .as_ref()
        .and_then(XformSchema::reset_xform_stack)
        .and_then(|reset| reset.value(0.0).ok())
        .unwrap_or(false);
    LocalXform { matrix, reset }
}

fn compose(
    precision: Precision,
    parent: Option<DMat4>,
    local: Option<DMat4>,
    reset: bool,
) -> Option<DMat4> {
    if reset {
        return local;
    }
    match (parent, local) {
        (parent, None) => parent,
        (None, local) => local,
        (Some(parent), Some(local)) => Some(match precision {
            Precision::F64 => parent * local,
            Precision::F32 => (parent.as_mat4() * local.as_mat4()).as_dmat4(),
        }),
    }
}

/// The chain of local transforms that a prim's world matrix is made of, nearest first, ending
/// at a reset or at the root.
fn xform_chain(input: &dyn SceneIndex, path: &Path) -> Vec<LocalXform> {
    let mut chain = Vec::new();
    for ancestor in path.ancestors() {
        let local = local_xform(input, &ancestor);
        let reset = local.reset;
        chain.push(local);
        if reset {
            break;
        }
    }
    chain
}

/// The flattened `xform` container and its `matrix` in one allocation: the matrix is cached at
/// offset 0, and at any other offset once it is read there (motion-blur samples: computed up the
/// chain, kept unless a notice came while computing); `resetXformStack` is always true.
struct FlattenedXform {
    /// The world matrix at offset 0; `None` when no matrix is authored up the chain.
    world: Option<DMat4>,
    path: Path,
    /// One handle for the input and the epoch: every handle counted on a shared object
    /// is a cache line the sync threads take turns writing.
    source: Arc<Source>,
    precision: Precision,
    me: Weak<FlattenedXform>,
    /// World matrices at the other offsets read, allocated at the first such read (a prim
    /// that is never read off 0, nearly all, pays one pointer).
    offsets: OnceLock<Box<Mutex<KeptOffsets>>>,
}

/// World matrices by shutter offset.
type KeptOffsets = SmallVec<[(f32, DMat4); 2]>;

/// Offsets other than 0 kept per flattened xform: a renderer's shutter takes a few samples.
const KEPT_OFFSETS: usize = 8;

static TRUE: LazyLock<DataSource> = LazyLock::new(|| RetainedSampled::data_source(true));

impl ContainerDataSource for FlattenedXform {
    fn names(&self) -> Names {
        [tokens().matrix, tokens().reset_xform_stack]
            .into_iter()
            .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        if name == tokens().matrix {
            let me: SampledHandle = self.me.upgrade()?;
            Some(DataSource::Sampled(me))
        } else if name == tokens().reset_xform_stack {
            Some(TRUE.clone())
        } else {
            None
        }
    }
}

impl SampledDataSource for FlattenedXform {
    fn value(&self, shutter_offset: f32) -> Value {
        if shutter_offset == 0.0 {
            return Value::Matrix4d(self.world.unwrap_or(DMat4::IDENTITY));
        }
        let offsets = self.offsets.get_or_init(Box::default);
        if let Some((_, kept)) = lock(offsets)
            .iter()
            .find(|(offset, _)| offset.to_bits() == shutter_offset.to_bits())
        {
            return Value::Matrix4d(*kept);
        }
        let epoch = self.source.epoch.load(Ordering::Acquire);
        let chain = xform_chain(self.source.input.as_ref(), &self.path);
        let world = chain
            .iter()
            .rev()
            .fold(None, |world, local| {
                let matrix = local
                    .matrix
                    .as_ref()
                    .and_then(|m| m.value(shutter_offset).ok());
                compose(self.precision, world, matrix, local.reset)
            })
            .unwrap_or(DMat4::IDENTITY);
        let mut kept = lock(offsets);
        // A notice during the walk may have made it read a mix of old and new opinions.
        if self.source.epoch.load(Ordering::Acquire) == epoch && kept.len() < KEPT_OFFSETS {
            kept.push((shutter_offset, world));
        }
        Value::Matrix4d(world)
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Matrix4d)
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        let chain = xform_chain(self.source.input.as_ref(), &self.path);
        let sources: Vec<SampledHandle> = chain
            .iter()
            .filter_map(|l| l.matrix.as_ref().map(|m| m.source().clone()))
            .collect();
        merged_sample_times(&sources, start, end)
    }
}

impl Inner {
    fn cached<T>(&self, path: &Path, pick: impl Fn(&Entry) -> Option<T>) -> Option<T> {
        read(&self.cache).entries.get(path).and_then(pick)
    }

    /// Caches values computed from a walk started at `epoch`, unless a notice invalidated
    /// something since (the values may be stale then).
    fn store<T>(&self, epoch: u64, computed: Walk<T>, put: impl Fn(&mut Entry, T)) {
        let mut cache = write(&self.cache);
        if self.source.epoch.load(Ordering::Acquire) != epoch {
            return;
        }
        for (path, value) in computed {
            put(cache.entry_mut(&path), value);
        }
    }

    fn xform_data_source(&self, path: &Path, world: Option<DMat4>) -> Arc<FlattenedXform> {
        Arc::new_cyclic(|me| FlattenedXform {
            world,
            path: path.clone(),
            source: self.source.clone(),
            precision: self.precision,
            me: me.clone(),
            offsets: OnceLock::new(),
        })
    }

    /// The flattened `name` of `path`, computed from `own`, the input data got at `epoch`
    /// (a result is cached only if no notice came since: `own` may be stale by then).
    fn flattened(
        &self,
        path: &Path,
        own: Option<&ContainerHandle>,
        name: Name,
        epoch: u64,
    ) -> DataSource {
        match name {
            Name::Xform => Xform::data_source(self.resolve::<Xform>(path, own, epoch)),
            Name::Visibility => {
                Visibility::data_source(self.resolve::<Visibility>(path, own, epoch))
            }
            Name::Purpose => Purpose::data_source(self.resolve::<Purpose>(path, own, epoch)),
            Name::Primvars => Primvars::data_source(self.resolve::<Primvars>(path, own, epoch)),
            Name::MaterialBindings => {
                MaterialBindings::data_source(self.resolve::<MaterialBindings>(path, own, epoch))
            }
        }
    }

    /// The flattened `name` of `path` if it is cached: handing it out computes nothing.
    fn cached_flattened(&self, path: &Path, name: Name) -> Option<DataSource> {
        match name {
            Name::Xform => self.cached_data_source::<Xform>(path),
            Name::Visibility => self.cached_data_source::<Visibility>(path),
            Name::Purpose => self.cached_data_source::<Purpose>(path),
            Name::Primvars => self.cached_data_source::<Primvars>(path),
            Name::MaterialBindings => self.cached_data_source::<MaterialBindings>(path),
        }
    }
}

/// A prim's data as the flattening scene index serves it: the input data it was made from, and
/// the epoch read *before* that data was got, so that values computed from it are cached only
/// if no notice came since.
struct FlattenedPrim {
    input: Option<ContainerHandle>,
    path: Path,
    epoch: u64,
    inner: Arc<Inner>,
}

impl ContainerDataSource for FlattenedPrim {
    fn names(&self) -> Names {
        let mut names: Names = self.input.as_ref().map(|c| c.names()).unwrap_or_default();
        names.retain(|name| Name::from_token(*name).is_none());
        names.extend(NAMES.into_iter().map(Name::token));
        names
    }

    fn sample_at(&self, locator: &[Token], shutter_offset: f32) -> Option<Value> {
        // A flattened field's value straight from the resolver (cached or computed now), without
        // the deferred container the walk would allocate.
        let t = tokens();
        let own = self.input.as_ref();
        match locator {
            [xform, matrix]
                if *xform == t.xform && *matrix == t.matrix && shutter_offset == 0.0 =>
            {
                let world = self
                    .inner
                    .resolve::<Xform>(&self.path, own, self.epoch)
                    .world;
                Some(Value::Matrix4d(world.unwrap_or(DMat4::IDENTITY)))
            }
            [visibility, field] if *visibility == t.visibility && *field == t.visibility => {
                let resolved = self
                    .inner
                    .resolve::<Visibility>(&self.path, own, self.epoch);
                walk(
                    resolved.as_container()?.as_ref(),
                    &locator[1..],
                    shutter_offset,
                )
            }
            [purpose, field] if *purpose == t.purpose && *field == t.purpose => {
                let resolved = self.inner.resolve::<Purpose>(&self.path, own, self.epoch);
                walk(
                    resolved.as_container()?.as_ref(),
                    &locator[1..],
                    shutter_offset,
                )
            }
            _ => walk(self, locator, shutter_offset),
        }
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let Some(flattened) = Name::from_token(name) else {
            return self.input.as_ref()?.get(name);
        };
        if let Some(cached) = self.inner.cached_flattened(&self.path, flattened) {
            return Some(cached);
        }
        let deferred = Arc::new_cyclic(|me| Deferred {
            name: flattened,
            path: self.path.clone(),
            own: self.input.clone(),
            epoch: self.epoch,
            inner: self.inner.clone(),
            resolved: OnceLock::new(),
            me: me.clone(),
        });
        Some(DataSource::Container(deferred))
    }
}

fn empty_container() -> DataSource {
    DataSource::Container(RetainedContainer::empty())
}

/// A flattened name not computed yet: handing it out, and handing out its fields, computes
/// nothing. `xform`, `visibility` and `purpose` compute when a value is read; `primvars` and
/// `materialBindings` when their names or children are asked (which primvars and bindings a
/// prim has depends on its ancestors' values). The result is resolved once per handle.
struct Deferred {
    name: Name,
    path: Path,
    own: Option<ContainerHandle>,
    epoch: u64,
    inner: Arc<Inner>,
    resolved: OnceLock<DataSource>,
    me: Weak<Deferred>,
}

impl Deferred {
    fn resolve(&self) -> Option<&ContainerHandle> {
        self.resolved
            .get_or_init(|| {
                self.inner
                    .flattened(&self.path, self.own.as_ref(), self.name, self.epoch)
            })
            .as_container()
    }

    /// The one sampled field of `xform`, `visibility` or `purpose`.
    fn field(&self) -> Option<Token> {
        let t = tokens();
        match self.name {
            Name::Xform => Some(t.matrix),
            Name::Visibility => Some(t.visibility),
            Name::Purpose => Some(t.purpose),
            Name::Primvars | Name::MaterialBindings => None,
        }
    }

    fn resolved_field(&self) -> Option<SampledHandle> {
        self.resolve()?.get(self.field()?)?.as_sampled().cloned()
    }
}

impl ContainerDataSource for Deferred {
    fn names(&self) -> Names {
        match self.field() {
            Some(field) if self.name == Name::Xform => {
                [field, tokens().reset_xform_stack].into_iter().collect()
            }
            Some(field) => std::iter::once(field).collect(),
            None => self.resolve().map(|c| c.names()).unwrap_or_default(),
        }
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        match self.field() {
            Some(field) if name == field => Some(DataSource::Sampled(self.me.upgrade()?)),
            Some(_) if self.name == Name::Xform && name == tokens().reset_xform_stack => {
                Some(TRUE.clone())
            }
            Some(_) => None,
            None => self.resolve()?.get(name),
        }
    }
}

impl SampledDataSource for Deferred {
    fn value(&self, shutter_offset: f32) -> Value {
        self.resolved_field()
            .map_or(Value::Empty, |field| field.value(shutter_offset))
    }

    fn value_kind(&self) -> Option<ValueKind> {
        match self.name {
            Name::Xform => Some(ValueKind::Matrix4d),
            Name::Visibility => Some(ValueKind::Bool),
            Name::Purpose => Some(ValueKind::Token),
            Name::Primvars | Name::MaterialBindings => None,
        }
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        self.resolved_field()?.sample_times(start, end)
    }
}

/// Flattens transforms, visibility, purpose, constant primvars and material bindings; see the
/// module docs.
pub struct FlatteningSceneIndex {
    inner: Arc<Inner>,
    sender: NoticeSender,
    input: FilterInput,
}

impl FlatteningSceneIndex {
    /// Flattens `input` in double precision.
    pub fn new(input: SceneIndexHandle) -> Arc<FlatteningSceneIndex> {
        FlatteningSceneIndex::with_precision(input, Precision::F64)
    }

    /// Flattens `input` composing matrices at `precision`.
    pub fn with_precision(
        input: SceneIndexHandle,
        precision: Precision,
    ) -> Arc<FlatteningSceneIndex> {
        let inner = Arc::new(Inner {
            source: Arc::new(Source {
                input: input.clone(),
                epoch: AtomicU64::new(0),
            }),
            precision,
            cache: RwLock::default(),
            bindings: RwLock::new(FxHashMap::default()),
        });
        Arc::new_cyclic(|me| FlatteningSceneIndex {
            inner,
            sender: NoticeSender::new(),
            input: FilterInput::new(input, me.clone()),
        })
    }

    /// The input scene index.
    pub fn input(&self) -> &SceneIndexHandle {
        self.input.scene()
    }

    /// Number of prims with at least one cached flattened value (for tests and benchmarks).
    pub fn cached_prim_count(&self) -> usize {
        read(&self.inner.cache)
            .entries
            .values()
            .filter(|e| NAMES.iter().any(|&n| e.has(n)))
            .count()
    }

    /// Takes the cache for an invalidation and bumps the epoch while holding it: a computation
    /// that read the epoch before the bump cannot store, and one that reads it after finds the
    /// invalidated cache (there is no window between the two).
    fn invalidate(&self) -> RwLockWriteGuard<'_, Cache> {
        let cache = write(&self.inner.cache);
        self.inner.source.epoch.fetch_add(1, Ordering::AcqRel);
        cache
    }
}

impl SceneIndex for FlatteningSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        // Read before the input: a notice between the two makes the values stale, not cached.
        let epoch = self.inner.source.epoch.load(Ordering::Acquire);
        let input = self.inner.source.input.prim(path);
        let data = FlattenedPrim {
            input: input.data,
            path: path.clone(),
            epoch,
            inner: self.inner.clone(),
        };
        Prim {
            ty: input.ty,
            data: Some(Arc::new(data)),
        }
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        self.inner.source.input.child_prim_names(path)
    }

    fn notice_sender(&self) -> &NoticeSender {
        &self.sender
    }
}

/// The flattened names a locator set touches, with the locators to dirty on descendants.
fn touched_names(locators: &LocatorSet) -> SmallVec<[Name; 5]> {
    NAMES
        .into_iter()
        .filter(|name| locators.intersects(&Locator::from_token(name.token())))
        .collect()
}

impl SceneIndexObserver for FlatteningSceneIndex {
    fn prims_added(&self, _input: &dyn SceneIndex, entries: &[AddedEntry]) {
        let mut dirtied = Vec::new();
        {
            let mut cache = self.invalidate();
            for entry in entries {
                cache.invalidate_descendants(&entry.path, &NAMES, &mut dirtied);
                if let Some(own) = cache.entries.get_mut(&entry.path) {
                    for name in NAMES {
                        own.clear(name);
                    }
                }
            }
        }
        self.sender.send_added(self, entries);
        notice::merge_dirtied(&mut dirtied);
        self.sender.send_dirtied(self, &dirtied);
    }

    fn prims_removed(&self, _input: &dyn SceneIndex, entries: &[RemovedEntry]) {
        {
            let mut cache = self.invalidate();
            for entry in entries {
                cache.remove_subtree(&entry.path);
            }
        }
        self.sender.send_removed(self, entries);
    }

    fn prims_dirtied(&self, _input: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        if entries
            .iter()
            .all(|entry| touched_names(&entry.locators).is_empty())
        {
            self.sender.send_dirtied(self, entries);
            return;
        }
        let mut descendants: Vec<DirtiedEntry> = Vec::new();
        {
            let mut cache = self.invalidate();
            for entry in entries {
                let names = touched_names(&entry.locators);
                if names.is_empty() {
                    continue;
                }
                if let Some(own) = cache.entries.get_mut(&entry.path) {
                    for &name in &names {
                        own.clear(name);
                    }
                }
                cache.invalidate_descendants(&entry.path, &names, &mut descendants);
            }
        }
        if descendants.is_empty() {
            // Nothing cached below: the batch is unchanged, forwarded as the same slice.
            self.sender.send_dirtied(self, entries);
            return;
        }
        let mut out: Vec<DirtiedEntry> = Vec::with_capacity(entries.len() + descendants.len());
        out.extend_from_slice(entries);
        out.append(&mut descendants);
        if entries.len() > 1 {
            // Descendants of one entry are distinct and below it; only several inputs repeat.
            notice::merge_dirtied(&mut out);
        }
        self.sender.send_dirtied(self, &out);
    }
}

mod inherited;
#[cfg(test)]
mod tests;

use inherited::{Inherited, MaterialBindings, Primvars, Purpose, Visibility, Xform};
