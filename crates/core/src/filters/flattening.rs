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
//! container. The three one-value containers, and their fields, are *views* of the prim's own
//! data source (`#[repr(transparent)]`, bytemuck's `TransparentWrapper`): handing one out
//! allocates nothing, and each value read asks the cache (a read through an old handle sees
//! what is cached now).
//!
//! Results are cached per prim and name as plain values (a bool, a token, an index into a
//! chunked slab of world matrices), at shutter offset 0 and at up to eight other offsets once
//! read there (motion-blur samples, computed walking the ancestors). A read walks up only to
//! the nearest cached ancestor, in a loop: any depth is fine; a reader going down the
//! hierarchy finds the parent cached in the same look at the cache as the prim itself. Three
//! things are not stored when a prim's own value is read, because nobody may need them: a
//! value the prim's own opinion decides (a transform that resets the stack, as every legacy
//! prim's; `visibility` false; an authored `purpose`), which the read has in hand and costs
//! less to read again than to store; the constant primvars the prim passes down (finding
//! them reads every primvar's interpolation); and a world matrix on its first read (a sync
//! reads each prim it syncs once): the prim is only marked handed out, so that an edit above
//! dirties it, and its world is kept from its second read on. A child's walk stores what it
//! needs on the prim's entry.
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
//! notice still answers (from the cache, else from its own input data) but caches nothing.
//!
//! [`MaterialBindingsSchema::resolved_binding`]: crate::schema::MaterialBindingsSchema::resolved_binding

use bytemuck::{TransparentWrapper, TransparentWrapperAlloc};
use glam::DMat4;
use rustc_hash::FxHashMap;
use smallvec::SmallVec;

use crate::data_source::leaf::{self, PURPOSE, VISIBILITY, XFORM};
use crate::data_source::retained::RetainedContainer;
use crate::data_source::{
    ContainerDataSource, ContainerHandle, DataSource, Names, SampleTimes, SampledDataSource,
    SampledHandle, TypedSampled, merged_sample_times, walk, walk_fields,
};
use crate::legacy::MeshTopology;
use crate::locator::Locator;
use crate::locator_set::LocatorSet;
use crate::path::Path;
use crate::scene_index::filter_input::FilterInput;
use crate::scene_index::notice::{self, AddedEntry, DirtiedEntry, RemovedEntry};
use crate::scene_index::{NoticeSender, Prim, SceneIndex, SceneIndexHandle, SceneIndexObserver};
use crate::schema::XformSchema;
use crate::sync::{
    Arc, AtomicU64, Mutex, OnceLock, Ordering, RwLock, RwLockWriteGuard, Weak, lock, read, write,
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
        // Compared in turn against one look at the token table: every read through a
        // flattened prim asks this, and finding it in `NAMES` fetched the table per name.
        let t = tokens();
        if token == t.xform {
            Some(Name::Xform)
        } else if token == t.visibility {
            Some(Name::Visibility)
        } else if token == t.purpose {
            Some(Name::Purpose)
        } else if token == t.primvars {
            Some(Name::Primvars)
        } else if token == t.material_bindings {
            Some(Name::MaterialBindings)
        } else {
            None
        }
    }
}

/// The prims of one walk up the hierarchy, nearest first (or, computed, farthest first): a
/// handful in the common case, so they stay on the stack.
type Walk<T> = SmallVec<[(Path, T); 4]>;

/// One resolved binding: purpose key, material path, strongerThanDescendants.
type Binding = (Token, Path, bool);

/// Named primvar containers, as passed from a prim to its children; nothing passed (the
/// common case: few prims above the leaves hold constant primvars) is no allocation, so
/// handing it down counts no reference every child of a parent, on every sync thread, would
/// write.
#[derive(Clone, Default)]
struct InheritedPrimvars(Option<Arc<[(Token, DataSource)]>>);

impl InheritedPrimvars {
    fn is_empty(&self) -> bool {
        self.0.is_none()
    }

    fn iter(&self) -> impl Iterator<Item = &(Token, DataSource)> {
        self.0.iter().flat_map(|passed| passed.iter())
    }
}

impl From<Vec<(Token, DataSource)>> for InheritedPrimvars {
    fn from(passed: Vec<(Token, DataSource)>) -> InheritedPrimvars {
        InheritedPrimvars((!passed.is_empty()).then(|| Arc::from(passed)))
    }
}

/// One prim's cached values: the three one-value names inline (24 bytes), the rest boxed (a
/// reader of visibility or purpose alone pays no box; few prims keep primvars, bindings or
/// motion samples).
#[derive(Default)]
struct Entry {
    /// Where the world matrix at offset 0 is, once computed.
    xform: World,
    visibility: Option<bool>,
    purpose: Option<Token>,
    others: Option<Box<Others>>,
}

#[derive(Default)]
struct Others {
    /// World matrices at the shutter offsets other than 0 read so far (at most
    /// [`KEPT_OFFSETS`]); cleared with `xform`.
    offsets: Vec<(f32, DMat4)>,
    /// Constant primvars this prim passes to its children (found when a child first asks),
    /// and the handed-out container.
    primvars: Option<(PassedPrimvars, FlatPrimvars)>,
    bindings: Option<(Arc<[Binding]>, Option<DataSource>)>,
}

/// Offsets other than 0 kept per prim: a renderer's shutter takes a few samples.
const KEPT_OFFSETS: usize = 8;

impl Entry {
    fn has(&self, name: Name) -> bool {
        let others = self.others();
        match name {
            Name::Xform => {
                self.xform != World::UNCACHED || others.is_some_and(|o| !o.offsets.is_empty())
            }
            Name::Visibility => self.visibility.is_some(),
            Name::Purpose => self.purpose.is_some(),
            Name::Primvars => others.is_some_and(|o| o.primvars.is_some()),
            Name::MaterialBindings => others.is_some_and(|o| o.bindings.is_some()),
        }
    }

    /// Clears `name`, giving a world matrix's slot back to `worlds`; true if it was cached.
    fn clear(&mut self, name: Name, worlds: &mut Worlds) -> bool {
        let had = self.has(name);
        let others = self.others.as_deref_mut();
        match name {
            Name::Xform => {
                worlds.release(std::mem::take(&mut self.xform));
                if let Some(others) = others {
                    others.offsets.clear();
                }
            }
            Name::Visibility => self.visibility = None,
            Name::Purpose => self.purpose = None,
            Name::Primvars => {
                if let Some(others) = others {
                    others.primvars = None;
                }
            }
            Name::MaterialBindings => {
                if let Some(others) = others {
                    others.bindings = None;
                }
            }
        }
        had
    }

    fn others(&self) -> Option<&Others> {
        self.others.as_deref()
    }

    fn others_mut(&mut self) -> &mut Others {
        self.others.get_or_insert_with(Box::default)
    }

    fn kept_offset(&self, shutter_offset: f32) -> Option<DMat4> {
        self.others()?
            .offsets
            .iter()
            .find(|(offset, _)| offset.to_bits() == shutter_offset.to_bits())
            .map(|(_, world)| *world)
    }
}

/// Where a prim's world matrix at offset 0 is: not computed, computed with no matrix authored
/// anywhere up the chain, or computed at an index of [`Worlds`]. Four bytes (an enum with a
/// `u32` index would be eight), so that an entry holds visibility beside it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct World(u32);

impl World {
    const UNCACHED: World = World(u32::MAX);
    const UNAUTHORED: World = World(u32::MAX - 1);
    /// Computed and handed out once, not kept (see `Xform::store_read`): not cached, but an
    /// edit above dirties the prim.
    const HANDED_OUT: World = World(u32::MAX - 2);

    /// The index into [`Worlds`], when computed and authored.
    fn index(self) -> Option<u32> {
        (self.0 < World::HANDED_OUT.0).then_some(self.0)
    }
}

impl Default for World {
    fn default() -> World {
        World::UNCACHED
    }
}

/// The cached world matrices, in fixed-size chunks with a free list: a cache entry holds an
/// index, so it stays small, a cold read allocates nothing per prim, and growing never copies
/// a matrix. Its length is the most matrices cached at once.
#[derive(Default)]
struct Worlds {
    matrices: Chunked<DMat4, CHUNK>,
    free: Vec<u32>,
}

/// Matrices per chunk of [`Worlds`] (32 KiB).
const CHUNK: usize = 256;

impl Worlds {
    /// The cached value of `world`: `None` when not cached, `Some(None)` when unauthored.
    fn get(&self, world: World) -> Option<Option<DMat4>> {
        match world.index() {
            Some(index) => self.matrices.get(index).copied().map(Some),
            None if world == World::UNAUTHORED => Some(None),
            None => None,
        }
    }

    /// Stores `value` in place of `current` (reusing its slot).
    fn set(&mut self, current: World, value: Option<DMat4>) -> World {
        let Some(matrix) = value else {
            self.release(current);
            return World::UNAUTHORED;
        };
        if let Some(index) = current.index()
            && let Some(slot) = self.matrices.get_mut(index)
        {
            *slot = matrix;
            return current;
        }
        if let Some(index) = self.free.pop()
            && let Some(slot) = self.matrices.get_mut(index)
        {
            *slot = matrix;
            return World(index);
        }
        // Past four billion cached matrices, further ones are computed on each read.
        self.matrices
            .push(matrix, World::HANDED_OUT.0)
            .map_or(World::UNCACHED, World)
    }

    fn release(&mut self, world: World) {
        if let Some(index) = world.index() {
            self.free.push(index);
        }
    }
}

struct Inner {
    input: SceneIndexHandle,
    /// Bumped by every invalidation; a computation started before a bump does not cache.
    epoch: AtomicU64,
    precision: Precision,
    cache: RwLock<Cache>,
    bindings: RwLock<SharedBindings>,
}

/// One flattened `materialBindings` container per distinct set of resolved bindings, shared by
/// every prim that resolves to it (never invalidated: a container holds nothing but its
/// bindings). Sets that no cache entry or handed-out handle holds any more are pruned when
/// the map has doubled since the last prune, so it stays within twice the sets in use (a
/// session that rebinds many prims many times does not keep every set it ever saw).
#[derive(Default)]
struct SharedBindings {
    sets: FxHashMap<Arc<[Binding]>, DataSource>,
    prune_at: usize,
}

/// Below this many sets the shared bindings are never pruned.
const MIN_PRUNE: usize = 64;

impl SharedBindings {
    /// The shared container of `resolved`, `built` if there is none yet.
    fn share(&mut self, resolved: &Arc<[Binding]>, built: DataSource) -> DataSource {
        if let Some(known) = self.sets.get(resolved) {
            return known.clone();
        }
        if self.sets.len() >= self.prune_at.max(MIN_PRUNE) {
            self.sets.retain(|_, shared| match shared {
                DataSource::Container(container) => Arc::strong_count(container) > 1,
                _ => true,
            });
            self.prune_at = self.sets.len() * 2;
        }
        self.sets.insert(resolved.clone(), built.clone());
        built
    }
}

/// The local transform opinion of one prim.
struct LocalXform {
    matrix: Option<TypedSampled<DMat4>>,
    reset: bool,
}

fn local_xform(input: &dyn SceneIndex, path: &Path) -> LocalXform {
    let data = input.prim(path).data;
    let schema = data.as_ref().and_then(XformSchema::from_prim);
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

impl Inner {
    fn cached<T>(&self, path: &Path, pick: impl Fn(&Worlds, &Entry) -> Option<T>) -> Option<T> {
        let cache = read(&self.cache);
        cache.get(path).and_then(|entry| pick(&cache.worlds, entry))
    }

    /// Caches one prim computed from data got at `epoch` (as [`Inner::store_with`]); `parent`
    /// is the node of its parent if a look at the cache at `epoch` found one.
    fn store_one(
        &self,
        epoch: u64,
        path: &Path,
        parent: Option<u32>,
        put: impl FnOnce(&mut Worlds, &mut Entry),
    ) {
        self.store_with(epoch, |cache| {
            let slot = match parent {
                Some(parent) => cache.child_slot(path, parent),
                None => cache.slot(path),
            };
            if let Some((worlds, entry)) = slot {
                put(worlds, entry);
            }
        });
    }

    /// Hands `put` the cache to store values computed from data got at `epoch`, unless a
    /// notice came since (the values may be stale then); nodes found in a look at the cache at
    /// `epoch` are still there then.
    fn store_with(&self, epoch: u64, put: impl FnOnce(&mut Cache)) {
        let mut cache = write(&self.cache);
        if self.epoch.load(Ordering::Acquire) != epoch {
            return;
        }
        put(&mut cache);
    }

    /// The world matrix of `path` at a shutter offset other than 0: kept from an earlier read,
    /// or composed up the chain of local matrices sampled there (and kept, unless a notice came
    /// while composing: the walk may have read a mix of old and new opinions).
    fn world_at(&self, path: &Path, shutter_offset: f32) -> DMat4 {
        if let Some(kept) = self.cached(path, |_, entry| entry.kept_offset(shutter_offset)) {
            return kept;
        }
        let epoch = self.epoch.load(Ordering::Acquire);
        let chain = xform_chain(self.input.as_ref(), path);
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
        self.store_one(epoch, path, None, |_, entry| {
            if entry.kept_offset(shutter_offset).is_none() {
                let offsets = &mut entry.others_mut().offsets;
                if offsets.len() < KEPT_OFFSETS {
                    offsets.push((shutter_offset, world));
                }
            }
        });
        world
    }

    /// The sample times of `path`'s world matrix: those of every local matrix up the chain.
    fn world_sample_times(&self, path: &Path, start: f32, end: f32) -> Option<SampleTimes> {
        let chain = xform_chain(self.input.as_ref(), path);
        let sources: Vec<SampledHandle> = chain
            .iter()
            .filter_map(|l| l.matrix.as_ref().map(|m| m.source().clone()))
            .collect();
        merged_sample_times(&sources, start, end)
    }
}

/// A prim's data as the flattening scene index serves it: the input data it was made from, and
/// the epoch read *before* that data was got, so that values computed from it are cached only
/// if no notice came since.
struct FlattenedPrim {
    input: Option<ContainerHandle>,
    path: Path,
    epoch: u64,
    shard: Arc<Shard>,
    /// The flattened primvars, resolved by the first primvar read through this handle (as a
    /// deferred container resolves once): a sync holds one handle and reads several.
    primvars: OnceLock<FlatPrimvars>,
    me: Weak<FlattenedPrim>,
}

/// The flattening's state as a flattened prim holds it: one of several handles, picked by the
/// thread that asks for the prim, so that prims handed out to parallel syncs count their
/// references on different cache lines instead of all writing one shared count twice a prim.
#[repr(align(128))]
struct Shard {
    inner: Arc<Inner>,
    /// The last parent a thread of this shard found cached passing no constant primvars, and
    /// the epoch it was found at. Its next children (a sync goes through siblings in turn) skip
    /// the look at the cache: a read lock every sync thread takes is a cache line they pass
    /// between them on every prim.
    no_primvars_below: Mutex<Option<(u64, Path)>>,
}

impl Shard {
    fn new(inner: Arc<Inner>) -> Shard {
        Shard {
            inner,
            no_primvars_below: Mutex::new(None),
        }
    }

    /// [`Inner::passes_no_primvars`] of `path`'s parent (true for the root), remembered for
    /// the parent's next children until a notice bumps the epoch.
    fn inherits_no_primvars(&self, path: &Path) -> bool {
        let Some(parent) = path.parent() else {
            return true;
        };
        let epoch = self.inner.epoch.load(Ordering::Acquire);
        let remembered = lock(&self.no_primvars_below)
            .as_ref()
            .is_some_and(|(at, known)| *at == epoch && known == parent);
        if remembered {
            return true;
        }
        match self.inner.passes_no_primvars(parent) {
            Some(at) => {
                *lock(&self.no_primvars_below) = Some((at, parent.clone()));
                true
            }
            None => false,
        }
    }
}

/// Handles per flattening scene index (more than the threads that commonly sync at once).
const SHARDS: usize = 16;

impl FlattenedPrim {
    fn inner(&self) -> &Inner {
        &self.shard.inner
    }

    /// This prim handed out as the view `V` (no allocation).
    fn view<V: TransparentWrapper<FlattenedPrim> + ContainerDataSource + 'static>(
        &self,
    ) -> Option<DataSource> {
        Some(DataSource::Container(V::wrap_arc(self.me.upgrade()?)))
    }

    fn world(&self, shutter_offset: f32) -> DMat4 {
        if shutter_offset == 0.0 {
            self.inner()
                .resolve::<Xform>(&self.path, self.input.as_ref(), self.epoch)
                .unwrap_or(DMat4::IDENTITY)
        } else {
            self.inner().world_at(&self.path, shutter_offset)
        }
    }

    fn visible(&self) -> bool {
        self.inner()
            .resolve::<Visibility>(&self.path, self.input.as_ref(), self.epoch)
    }

    fn purpose(&self) -> Token {
        self.inner()
            .resolve::<Purpose>(&self.path, self.input.as_ref(), self.epoch)
    }

    /// The flattened primvars, resolved once per handle.
    fn flat_primvars(&self) -> &FlatPrimvars {
        self.primvars.get_or_init(|| {
            self.inner()
                .resolve::<Primvars>(&self.path, self.input.as_ref(), self.epoch)
        })
    }

    /// Where a read below `primvars` is answered: by the input when nothing is inherited
    /// (found without resolving when the parent is cached), else by the resolved primvars.
    fn primvars_read(&self) -> PrimvarsRead<'_> {
        let input = || {
            self.input
                .as_ref()
                .map_or(PrimvarsRead::Nothing, PrimvarsRead::From)
        };
        if self.primvars.get().is_none() && self.shard.inherits_no_primvars(&self.path) {
            return input();
        }
        match self.flat_primvars() {
            FlatPrimvars::Own(_) => input(),
            FlatPrimvars::Nothing => PrimvarsRead::Nothing,
            FlatPrimvars::Composed(data) => match data.as_container() {
                Some(composed) => PrimvarsRead::Composed(composed),
                None => PrimvarsRead::Nothing,
            },
        }
    }

    /// The flattened container `A` (primvars, bindings): cached, or deferred until asked.
    fn contained<A: Contained>(&self) -> DataSource {
        if let Some(cached) = self.inner().cached(&self.path, A::cached_output) {
            return A::data_source(cached);
        }
        DataSource::Container(Arc::new(Deferred {
            resolve: |inner, path, own, epoch| A::data_source(inner.resolve::<A>(path, own, epoch)),
            path: self.path.clone(),
            own: self.input.clone(),
            epoch: self.epoch,
            inner: self.shard.inner.clone(),
            resolved: OnceLock::new(),
        }))
    }
}

impl ContainerDataSource for FlattenedPrim {
    fn names(&self) -> Names {
        let mut names: Names = self.input.as_ref().map(|c| c.names()).unwrap_or_default();
        names.retain(|name| Name::from_token(*name).is_none());
        names.extend(NAMES.into_iter().map(Name::token));
        names
    }

    fn sample_at(&self, locator: &[Token], shutter_offset: f32) -> Option<Value> {
        // A flattened field's value straight from the resolver, without a view per level.
        let t = tokens();
        match locator {
            [xform, matrix] if *xform == t.xform && *matrix == t.matrix => {
                Some(Value::Matrix4d(self.world(shutter_offset)))
            }
            // `resetXformStack`: a flattened matrix is a world matrix.
            [xform, field] if *xform == t.xform => leaf::constant(XFORM, *field),
            [visibility, field] if *visibility == t.visibility && *field == t.visibility => {
                Some(Value::Bool(self.visible()))
            }
            [purpose, field] if *purpose == t.purpose && *field == t.purpose => {
                Some(Value::Token(self.purpose()))
            }
            // A prim inheriting no constant primvars has its own as they are: the input
            // answers, by locator (a legacy prim without building its primvars containers).
            [primvars, _, ..] if *primvars == t.primvars => match self.primvars_read() {
                PrimvarsRead::From(input) => input.sample_at(locator, shutter_offset),
                PrimvarsRead::Nothing => None,
                PrimvarsRead::Composed(composed) => {
                    walk(composed.as_ref(), &locator[1..], shutter_offset)
                }
            },
            _ => walk(self, locator, shutter_offset),
        }
    }

    /// Fields below a name this filter does not flatten are the input's: it answers them all
    /// at once (a legacy prim reads a whole mesh topology with one delegate call). Fields below
    /// one primvar are answered as [`sample_at`](Self::sample_at) answers each: by the input
    /// when the prim inherits no constant primvars, else from the composed primvars.
    fn sample_fields(
        &self,
        base: &[Token],
        fields: &[&[Token]],
        shutter_offset: f32,
        each: &mut dyn FnMut(usize, Value),
    ) {
        let primvars = tokens().primvars;
        match (base, &self.input) {
            ([first, ..], Some(input)) if Name::from_token(*first).is_none() => {
                input.sample_fields(base, fields, shutter_offset, each)
            }
            ([first, _, ..], _) if *first == primvars => match self.primvars_read() {
                PrimvarsRead::From(input) => {
                    input.sample_fields(base, fields, shutter_offset, each)
                }
                PrimvarsRead::Nothing => {}
                PrimvarsRead::Composed(composed) => {
                    composed.sample_fields(&base[1..], fields, shutter_offset, each)
                }
            },
            _ => walk_fields(self, base, fields, shutter_offset, each),
        }
    }

    /// The world matrix from the resolver, as `xform/matrix` reads.
    fn sample_transform(&self, shutter_offset: f32) -> Option<DMat4> {
        Some(self.world(shutter_offset))
    }

    /// A prim inheriting no constant primvars has its own as they are: the input answers.
    fn sample_primvar_value(&self, name: Token, shutter_offset: f32) -> Value {
        match self.primvars_read() {
            PrimvarsRead::From(input) => input.sample_primvar_value(name, shutter_offset),
            PrimvarsRead::Nothing => Value::Empty,
            PrimvarsRead::Composed(_) => {
                crate::data_source::walk_primvar_value(self, name, shutter_offset)
            }
        }
    }

    /// `mesh` is not flattened: the input's topology, whole.
    fn sample_mesh_topology(&self) -> Option<MeshTopology> {
        self.input.as_ref()?.sample_mesh_topology()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let Some(flattened) = Name::from_token(name) else {
            return self.input.as_ref()?.get(name);
        };
        match flattened {
            Name::Xform => self.view::<Leaf<XFORM>>(),
            Name::Visibility => self.view::<Leaf<VISIBILITY>>(),
            Name::Purpose => self.view::<Leaf<PURPOSE>>(),
            Name::Primvars => Some(match self.primvars.get() {
                Some(resolved) => Primvars::data_source(resolved.clone()),
                None => self.contained::<Primvars>(),
            }),
            Name::MaterialBindings => Some(self.contained::<MaterialBindings>()),
        }
    }
}

/// Who answers a read below a flattened prim's `primvars`.
enum PrimvarsRead<'a> {
    /// The input, by the same locator: nothing is inherited, so the flattened primvars are
    /// the input's own, whatever they are.
    From(&'a ContainerHandle),
    /// No one: the prim has no primvars.
    Nothing,
    /// The composed container, below `primvars`.
    Composed(&'a ContainerHandle),
}

/// A flattened container with one value field, which it serves itself: a view of the prim (see
/// the module docs); `KIND` is one of [`leaf`]'s kinds.
#[derive(TransparentWrapper)]
#[repr(transparent)]
struct Leaf<const KIND: u8>(FlattenedPrim);

impl<const KIND: u8> ContainerDataSource for Leaf<KIND> {
    fn names(&self) -> Names {
        leaf::names(KIND)
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        leaf::get(KIND, name, || {
            let me: Arc<Leaf<KIND>> = Leaf::<KIND>::wrap_arc(self.0.me.upgrade()?);
            Some(me)
        })
    }
}

impl<const KIND: u8> SampledDataSource for Leaf<KIND> {
    fn value(&self, shutter_offset: f32) -> Value {
        match KIND {
            XFORM => Value::Matrix4d(self.0.world(shutter_offset)),
            VISIBILITY => Value::Bool(self.0.visible()),
            _ => Value::Token(self.0.purpose()),
        }
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(leaf::value_kind(KIND))
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        // Visibility and purpose are flattened at offset 0: constant over the shutter.
        (KIND == XFORM)
            .then(|| self.0.inner().world_sample_times(&self.0.path, start, end))
            .flatten()
    }
}

fn empty_container() -> DataSource {
    DataSource::Container(RetainedContainer::empty())
}

/// The flattened `primvars` or `materialBindings` of a prim, not computed yet: handing it out
/// computes nothing; asking its names or children does (which primvars and bindings a prim has
/// depends on its ancestors' values), once per handle.
struct Deferred {
    resolve: fn(&Inner, &Path, Option<&ContainerHandle>, u64) -> DataSource,
    path: Path,
    own: Option<ContainerHandle>,
    epoch: u64,
    inner: Arc<Inner>,
    resolved: OnceLock<DataSource>,
}

impl Deferred {
    fn resolved(&self) -> Option<&ContainerHandle> {
        self.resolved
            .get_or_init(|| (self.resolve)(&self.inner, &self.path, self.own.as_ref(), self.epoch))
            .as_container()
    }
}

impl ContainerDataSource for Deferred {
    fn names(&self) -> Names {
        self.resolved().map(|c| c.names()).unwrap_or_default()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        self.resolved()?.get(name)
    }
}

/// Flattens transforms, visibility, purpose, constant primvars and material bindings; see the
/// module docs.
pub struct FlatteningSceneIndex {
    inner: Arc<Inner>,
    /// What the prims handed out hold (see [`Shard`]).
    shards: [Arc<Shard>; SHARDS],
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
            input: input.clone(),
            epoch: AtomicU64::new(0),
            precision,
            cache: RwLock::default(),
            bindings: RwLock::default(),
        });
        Arc::new_cyclic(|me| FlatteningSceneIndex {
            shards: std::array::from_fn(|_| Arc::new(Shard::new(inner.clone()))),
            inner,
            sender: NoticeSender::new(),
            input: FilterInput::new(input, me.clone()),
        })
    }

    /// The input scene index.
    pub fn input(&self) -> &SceneIndexHandle {
        self.input.scene()
    }

    /// Number of prims with at least one flattened value cached, or handed out and left to
    /// be computed again (a world matrix read once), which an edit above dirties (for tests
    /// and benchmarks).
    pub fn cached_prim_count(&self) -> usize {
        read(&self.inner.cache).count_holding(&NAMES)
    }

    /// Takes the cache for an invalidation and bumps the epoch while holding it: a computation
    /// that read the epoch before the bump cannot store, and one that reads it after finds the
    /// invalidated cache (there is no window between the two).
    fn invalidate(&self) -> RwLockWriteGuard<'_, Cache> {
        let cache = write(&self.inner.cache);
        self.inner.epoch.fetch_add(1, Ordering::AcqRel);
        cache
    }
}

impl SceneIndex for FlatteningSceneIndex {
    fn prim(&self, path: &Path) -> Prim {
        // Read before the input: a notice between the two makes the values stale, not cached.
        let epoch = self.inner.epoch.load(Ordering::Acquire);
        let input = self.inner.input.prim(path);
        let data = Arc::new_cyclic(|me| FlattenedPrim {
            input: input.data,
            path: path.clone(),
            epoch,
            shard: self.shards[crate::sync::thread_slot() % SHARDS].clone(),
            primvars: OnceLock::new(),
            me: me.clone(),
        });
        Prim {
            ty: input.ty,
            data: Some(data),
        }
    }

    fn child_prim_names(&self, path: &Path) -> Names {
        self.inner.input.child_prim_names(path)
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
                cache.clear_own(&entry.path, &NAMES);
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
        let mut forwarded = Forwarded {
            input: entries,
            out: Vec::new(),
        };
        {
            let mut cache = self.invalidate();
            for entry in entries {
                let names = touched_names(&entry.locators);
                if names.is_empty() {
                    continue;
                }
                cache.clear_own(&entry.path, &names);
                cache.invalidate_descendants(&entry.path, &names, &mut forwarded);
            }
        }
        let mut out = forwarded.out;
        if out.is_empty() {
            // Nothing cached below: the batch is unchanged, forwarded as the same slice.
            self.sender.send_dirtied(self, entries);
            return;
        }
        if entries.len() > 1 {
            // Descendants of one entry are distinct and below it; only several inputs repeat.
            notice::merge_dirtied(&mut out);
        }
        self.sender.send_dirtied(self, &out);
    }
}

/// What a dirtied batch forwards: its own entries, then the descendants they dirty. The
/// batch is copied when the first descendant comes (with none, it is forwarded as it is), so
/// the entries are written once, in place, however many descendants follow.
struct Forwarded<'a> {
    input: &'a [DirtiedEntry],
    out: Vec<DirtiedEntry>,
}

impl Extend<DirtiedEntry> for Forwarded<'_> {
    fn extend<I: IntoIterator<Item = DirtiedEntry>>(&mut self, descendants: I) {
        for entry in descendants {
            if self.out.is_empty() {
                self.out.extend_from_slice(self.input);
            }
            self.out.push(entry);
        }
    }
}

mod cache;
mod chunked;
mod inherited;
#[cfg(test)]
mod tests;

use cache::Cache;
use chunked::Chunked;

use inherited::{
    Contained, FlatPrimvars, MaterialBindings, PassedPrimvars, Primvars, Purpose, Visibility, Xform,
};
