//! One generic inherited-attribute resolver and the five flattened attributes as its
//! instances. An attribute says how a prim's own opinion is read from its input data, whether
//! that opinion decides the value whatever lies above (the walk up stops there), how a value
//! inherits from what the parent passes, and where it is cached; the resolver does the rest:
//! cache check, walk up to the nearest cached ancestor (or a deciding opinion, or the root) in
//! a loop, fold down, store under the epoch. Adding an attribute is one `impl` here and a
//! `Name` (its token, what it dirties and clears) with an arm in `FlattenedPrim::get`: a
//! one-value attribute is served by a view of the prim, a container-valued one ([`Contained`])
//! by a deferred container.

use glam::DMat4;
use smallvec::SmallVec;

use super::{
    Binding, Entry, InheritedPrimvars, Inner, Walk, World, Worlds, compose, empty_container,
};
use crate::data_source::overlay::OverlayContainer;
use crate::data_source::retained::RetainedContainer;
use crate::data_source::{ContainerHandle, DataSource};
use crate::path::Path;
use crate::schema::{
    MaterialBindingSchema, MaterialBindingsSchema, PrimvarsSchema, PurposeSchema, VisibilitySchema,
    XformSchema, value_at,
};
use crate::sync::{Arc, OnceLock, Ordering, read, write};
use crate::token::Token;
use crate::tokens::tokens;

/// One inherited attribute; see the module docs.
pub(super) trait Inherited {
    /// A prim's own opinion, read from its input data.
    type Opinion;
    /// What a prim passes to its children.
    type Passed: Clone;
    /// What is handed out for a prim.
    type Output: Clone;

    /// What a prim inherits when nothing above passes anything.
    fn unset() -> Self::Passed;
    /// The opinion of a prim whose input data is `data`.
    fn read(data: Option<&ContainerHandle>) -> Self::Opinion;
    /// True if `opinion` decides the value whatever lies above (the walk up stops).
    fn decides(_opinion: &Self::Opinion) -> bool {
        false
    }
    /// The value of a prim whose input data is `data` if its own opinion decides it, for an
    /// attribute that can tell so before the cache is looked at (more cheaply than the look: a
    /// lock and two lookups); the cache is then not looked at. `None` when the opinion does not
    /// decide, or the attribute does not tell before the look (the default).
    fn decided(_data: Option<&ContainerHandle>) -> Option<Self::Output> {
        None
    }
    /// The opinion of a prim for which [`decided`](Self::decided) gave `None`, read after the
    /// look at the cache: what that read has not told yet ([`read`](Self::read) by default).
    fn read_rest(data: Option<&ContainerHandle>) -> Self::Opinion {
        Self::read(data)
    }
    /// The value of the prim at `path` from what its parent passes and its own opinion.
    fn inherit(
        inner: &Inner,
        path: &Path,
        above: &Self::Passed,
        opinion: Self::Opinion,
    ) -> (Self::Passed, Self::Output);
    /// False if `output` is as cheap to compute again as to look up (it depends on nothing
    /// above, which the read just found passes nothing): the prim is then not stored, unless a
    /// child's walk stores it for what it passes down.
    fn worth_caching(_output: &Self::Output) -> bool {
        true
    }
    /// What a cached prim passes down.
    fn cached_passed(worlds: &Worlds, entry: &Entry) -> Option<Self::Passed>;
    /// What a cached prim hands out.
    fn cached_output(worlds: &Worlds, entry: &Entry) -> Option<Self::Output>;
    /// Caches a computed prim.
    fn store(worlds: &mut Worlds, entry: &mut Entry, passed: Self::Passed, output: Self::Output);
    /// Caches the prim a read asked for ([`store`](Self::store) caches the ancestors its walk
    /// computed on the way, for what they pass down).
    fn store_read(
        worlds: &mut Worlds,
        entry: &mut Entry,
        passed: Self::Passed,
        output: Self::Output,
    ) {
        Self::store(worlds, entry, passed, output);
    }
}

/// An inherited attribute whose value is a container (primvars, bindings).
pub(super) trait Contained: Inherited {
    /// The output as the prim's data source (an empty container where there is nothing).
    fn data_source(output: Self::Output) -> DataSource;
}

impl Inner {
    /// The attribute `A` of `path`, computed from `own`, the input data got at `epoch` (cached
    /// only if no notice came since). Walks up in a loop, to the nearest cached ancestor.
    pub(super) fn resolve<A: Inherited>(
        &self,
        path: &Path,
        own: Option<&ContainerHandle>,
        epoch: u64,
    ) -> A::Output {
        if let Some(output) = A::decided(own) {
            return output;
        }
        // One look at the cache for the prim and its parent: a reader going down the hierarchy
        // (a sync, a traversal) finds the parent cached, and then nothing is walked.
        let (parent_passed, parent_at) = {
            let cache = read(&self.cache);
            if let Some(output) = cache
                .get(path)
                .and_then(|entry| A::cached_output(&cache.worlds, entry))
            {
                return output;
            }
            let parent_at = path.parent().and_then(|parent| cache.find(parent));
            let passed = parent_at
                .and_then(|at| cache.entry_at(at))
                .and_then(|entry| A::cached_passed(&cache.worlds, entry));
            (passed, parent_at)
        };
        let opinion = A::read_rest(own);
        if A::decides(&opinion) {
            // Nothing above matters: the value is the prim's own opinion, which this read has
            // in hand, so storing it would cost more than reading it again (every legacy
            // prim's transform resets the stack). A child's walk caches it when it needs what
            // the prim passes down.
            return A::inherit(self, path, &A::unset(), opinion).1;
        }
        let near = if path.is_root() {
            Some(A::unset())
        } else {
            parent_passed
        };
        if let Some(passed) = near {
            let (own_passed, result) = A::inherit(self, path, &passed, opinion);
            if A::worth_caching(&result) {
                let output = result.clone();
                self.store_one(epoch, path, parent_at, |worlds, entry| {
                    A::store_read(worlds, entry, own_passed, output)
                });
            }
            return result;
        }
        // A registered parent that passes nothing cached (read once, or registered for
        // another name): what its own parent passes, for a walk of one step. Looked up only
        // now, not in the look above: a prim whose opinion decides never needs it.
        if let (Some(parent_at), Some(parent)) = (parent_at, path.parent())
            && let Some(above) = match parent.parent() {
                None => Some(A::unset()),
                Some(grandparent) => self.cached(grandparent, A::cached_passed),
            }
        {
            // A top-down traversal reads each prim before its children: the parent was read
            // once, so its world was not kept. Computed again from its input and kept, with
            // the prim, without a walk that looks at the cache once per step.
            let opinion_above = A::read(self.input.prim(parent).data.as_ref());
            let (passed, parent_output) = A::inherit(self, parent, &above, opinion_above);
            let (own_passed, result) = A::inherit(self, path, &passed, opinion);
            let output = result.clone();
            self.store_with(epoch, |cache| {
                if let Some((worlds, entry)) = cache.slot_at(parent_at) {
                    A::store(worlds, entry, passed, parent_output);
                }
                if let Some((worlds, entry)) = cache.child_slot(path, parent_at) {
                    A::store_read(worlds, entry, own_passed, output);
                }
            });
            return result;
        }
        let mut chain: Walk<A::Opinion> = Walk::new();
        let mut passed = A::unset();
        for ancestor in path.ancestors().skip(1) {
            if let Some(cached) = self.cached(&ancestor, A::cached_passed) {
                passed = cached;
                break;
            }
            let above = A::read(self.input.prim(&ancestor).data.as_ref());
            let decided = A::decides(&above);
            chain.push((ancestor, above));
            if decided {
                break;
            }
        }
        let mut computed: Walk<(A::Passed, A::Output)> = Walk::new();
        for (ancestor, above) in chain.into_iter().rev() {
            let (next, output) = A::inherit(self, &ancestor, &passed, above);
            passed = next.clone();
            computed.push((ancestor, (next, output)));
        }
        let (own_passed, result) = A::inherit(self, path, &passed, opinion);
        let output = result.clone();
        self.store_with(epoch, |cache| {
            for (ancestor, (passed, output)) in computed {
                if let Some((worlds, entry)) = cache.slot(&ancestor) {
                    A::store(worlds, entry, passed, output);
                }
            }
            if let Some((worlds, entry)) = cache.slot(path) {
                A::store_read(worlds, entry, own_passed, output);
            }
        });
        result
    }
}

/// `xform`: the world matrix.
pub(super) struct Xform;

/// A prim's own transform at shutter offset 0, read by locator (a legacy prim answers the
/// matrix with one delegate call).
pub(super) struct LocalAtZero {
    matrix: Option<DMat4>,
    reset: bool,
}

impl Inherited for Xform {
    type Opinion = LocalAtZero;
    /// The parent's world matrix (`None`: no matrix anywhere up the chain).
    type Passed = Option<DMat4>;
    type Output = Option<DMat4>;

    fn unset() -> Option<DMat4> {
        None
    }
    fn read(data: Option<&ContainerHandle>) -> LocalAtZero {
        LocalAtZero {
            matrix: local_matrix(data),
            reset: resets(data),
        }
    }
    fn decides(opinion: &LocalAtZero) -> bool {
        opinion.reset
    }
    /// Every legacy prim's transform resets the stack: its world is its own matrix, told by
    /// the flag before any look at the cache. The matrix through the transform's group read
    /// (one delegate call for a legacy prim, no `Value`): `compose` would give it back as it
    /// is, at either precision.
    fn decided(data: Option<&ContainerHandle>) -> Option<Option<DMat4>> {
        resets(data).then(|| data.and_then(|d| d.sample_transform(0.0)))
    }
    /// The flag was read (false): only the matrix is left.
    fn read_rest(data: Option<&ContainerHandle>) -> LocalAtZero {
        LocalAtZero {
            matrix: local_matrix(data),
            reset: false,
        }
    }
    fn inherit(
        inner: &Inner,
        _: &Path,
        above: &Option<DMat4>,
        local: LocalAtZero,
    ) -> (Option<DMat4>, Option<DMat4>) {
        let world = compose(inner.precision, *above, local.matrix, local.reset);
        (world, world)
    }
    fn cached_passed(worlds: &Worlds, entry: &Entry) -> Option<Option<DMat4>> {
        worlds.get(entry.xform)
    }
    fn cached_output(worlds: &Worlds, entry: &Entry) -> Option<Option<DMat4>> {
        worlds.get(entry.xform)
    }
    fn store(worlds: &mut Worlds, entry: &mut Entry, world: Option<DMat4>, _: Option<DMat4>) {
        entry.xform = worlds.set(entry.xform, world);
    }
    /// A world matrix is kept from its second read on: the first only marks the prim handed
    /// out (so that an edit above still dirties it). A sync reads each prim it syncs once, and
    /// keeping each matrix read once cost the cold flatten a 128-byte write a prim, into fresh
    /// pages, for a value read once; a second read computes it again from the cached parent.
    fn store_read(worlds: &mut Worlds, entry: &mut Entry, world: Option<DMat4>, _: Option<DMat4>) {
        entry.xform = match (entry.xform, world) {
            (World::UNCACHED, Some(_)) => World::HANDED_OUT,
            (current, world) => worlds.set(current, world),
        };
    }
}

/// A prim's own matrix at shutter offset 0 (`xform/matrix`). By locator, not through the
/// transform's group read (nor the schema's reader, which uses it): that one hands a retained
/// prim's matrix back through one more 136-byte move, which cost the cold flatten 13% of its
/// time (one call to `memcpy` a prim).
fn local_matrix(data: Option<&ContainerHandle>) -> Option<DMat4> {
    let t = tokens();
    value_at(data?, &[t.xform, t.matrix], 0.0)
}

/// Whether a prim's transform resets the stack (`xform/resetXformStack`).
fn resets(data: Option<&ContainerHandle>) -> bool {
    data.and_then(|d| XformSchema::read(d).reset_xform_stack(0.0))
        .unwrap_or(false)
}

/// `visibility`: invisible if the prim or any ancestor says so (USD's rule).
pub(super) struct Visibility;

impl Inherited for Visibility {
    type Opinion = Option<bool>;
    type Passed = bool;
    type Output = bool;

    fn unset() -> bool {
        true
    }
    fn read(data: Option<&ContainerHandle>) -> Option<bool> {
        VisibilitySchema::read(data?).visibility(0.0)
    }
    fn decides(opinion: &Option<bool>) -> bool {
        *opinion == Some(false)
    }
    fn inherit(_: &Inner, _: &Path, above: &bool, own: Option<bool>) -> (bool, bool) {
        let visible = *above && own != Some(false);
        (visible, visible)
    }
    fn cached_passed(_: &Worlds, entry: &Entry) -> Option<bool> {
        entry.visibility
    }
    fn cached_output(_: &Worlds, entry: &Entry) -> Option<bool> {
        entry.visibility
    }
    fn store(_: &mut Worlds, entry: &mut Entry, visible: bool, _: bool) {
        entry.visibility = Some(visible);
    }
}

/// `purpose`: the own opinion, else the parent's, else `geometry`.
pub(super) struct Purpose;

impl Inherited for Purpose {
    type Opinion = Option<Token>;
    type Passed = Token;
    type Output = Token;

    fn unset() -> Token {
        tokens().geometry
    }
    fn read(data: Option<&ContainerHandle>) -> Option<Token> {
        PurposeSchema::read(data?).purpose(0.0)
    }
    fn decides(opinion: &Option<Token>) -> bool {
        opinion.is_some()
    }
    fn inherit(_: &Inner, _: &Path, above: &Token, own: Option<Token>) -> (Token, Token) {
        let purpose = own.unwrap_or(*above);
        (purpose, purpose)
    }
    fn cached_passed(_: &Worlds, entry: &Entry) -> Option<Token> {
        entry.purpose
    }
    fn cached_output(_: &Worlds, entry: &Entry) -> Option<Token> {
        entry.purpose
    }
    fn store(_: &mut Worlds, entry: &mut Entry, purpose: Token, _: Token) {
        entry.purpose = Some(purpose);
    }
}

/// `primvars`: the own primvars, plus the constant primvars of ancestors not defined here.
pub(super) struct Primvars;

/// The constant primvars a prim passes to its children: its own constant ones over what its
/// parent passed. Finding its own means reading every primvar's interpolation, so it is done
/// when a child first asks: a leaf (nearly every prim a renderer syncs) never pays for it.
#[derive(Clone)]
pub(super) enum PassedPrimvars {
    /// Known.
    Ready(InheritedPrimvars),
    /// To be found from the prim's own primvars and what its parent passed, once.
    Pending {
        own: PrimvarsSchema,
        above: InheritedPrimvars,
        merged: OnceLock<InheritedPrimvars>,
    },
}

impl PassedPrimvars {
    /// The passed primvars, found on the first call (on this value: the cache asks its own).
    fn get(&self) -> &InheritedPrimvars {
        let (own, above, merged) = match self {
            PassedPrimvars::Ready(primvars) => return primvars,
            PassedPrimvars::Pending { own, above, merged } => (own, above, merged),
        };
        merged.get_or_init(|| {
            let constants = constant_primvars(own);
            if constants.is_empty() {
                return above.clone();
            }
            let mut merged: Vec<(Token, DataSource)> = constants.to_vec();
            merged.extend(
                above
                    .iter()
                    .filter(|(n, _)| !constants.iter().any(|(c, _)| c == n))
                    .cloned(),
            );
            InheritedPrimvars::from(merged)
        })
    }
}

/// A prim's flattened `primvars`.
#[derive(Clone)]
pub(super) enum FlatPrimvars {
    /// No primvars of its own, none inherited.
    Nothing,
    /// Exactly its own `primvars` container (nothing inherited), so a read can go straight to
    /// the input, by locator.
    Own(DataSource),
    /// Inherited constant primvars, under its own if it has any.
    Composed(DataSource),
}

impl Inherited for Primvars {
    type Opinion = Option<PrimvarsSchema>;
    type Passed = PassedPrimvars;
    type Output = FlatPrimvars;

    fn unset() -> PassedPrimvars {
        PassedPrimvars::Ready(InheritedPrimvars::default())
    }
    fn read(data: Option<&ContainerHandle>) -> Option<PrimvarsSchema> {
        PrimvarsSchema::from_prim(data?)
    }
    fn inherit(
        _: &Inner,
        _: &Path,
        above: &PassedPrimvars,
        own: Option<PrimvarsSchema>,
    ) -> (PassedPrimvars, FlatPrimvars) {
        let above = above.get();
        let data = match &own {
            None if above.is_empty() => FlatPrimvars::Nothing,
            None => FlatPrimvars::Composed(RetainedContainer::data_source(above.iter().cloned())),
            Some(authored) if above.is_empty() => {
                FlatPrimvars::Own(DataSource::Container(authored.container().clone()))
            }
            Some(authored) => {
                FlatPrimvars::Composed(DataSource::Container(OverlayContainer::handle([
                    authored.container().clone(),
                    RetainedContainer::handle(above.iter().cloned()),
                ])))
            }
        };
        let passed = match own {
            None => PassedPrimvars::Ready(above.clone()),
            Some(own) => PassedPrimvars::Pending {
                own,
                above: above.clone(),
                merged: OnceLock::new(),
            },
        };
        (passed, data)
    }
    fn cached_passed(_: &Worlds, entry: &Entry) -> Option<PassedPrimvars> {
        // Found on the cached value itself, so every later child reuses it.
        let (passed, _) = entry.others()?.primvars.as_ref()?;
        Some(PassedPrimvars::Ready(passed.get().clone()))
    }
    /// Own primvars as they are, or none: a leaf (nearly every prim a renderer syncs) keeps
    /// no cache entry for them.
    fn worth_caching(output: &FlatPrimvars) -> bool {
        matches!(output, FlatPrimvars::Composed(_))
    }
    fn cached_output(_: &Worlds, entry: &Entry) -> Option<FlatPrimvars> {
        entry.others()?.primvars.as_ref().map(|v| v.1.clone())
    }
    fn store(_: &mut Worlds, entry: &mut Entry, passed: PassedPrimvars, output: FlatPrimvars) {
        entry.others_mut().primvars = Some((passed, output));
    }
}

impl Inner {
    /// The epoch at which `parent` was found cached passing no constant primvars down, if it
    /// was: its children's flattened primvars are then their own as the input has them, and a
    /// read below them can go to the input without reading them here (a legacy prim would
    /// build its `primvars` container for that). `None` when that is not known yet: the
    /// caller resolves, which caches the parent for the next sibling. The epoch is read under
    /// the cache's lock, which an invalidation holds to bump it.
    pub(super) fn passes_no_primvars(&self, parent: &Path) -> Option<u64> {
        let cache = read(&self.cache);
        cache
            .get(parent)
            .and_then(|entry| entry.others()?.primvars.as_ref())
            .is_some_and(|(passed, _)| passed.get().is_empty())
            .then(|| self.epoch.load(Ordering::Acquire))
    }
}

impl Contained for Primvars {
    fn data_source(output: FlatPrimvars) -> DataSource {
        match output {
            FlatPrimvars::Nothing => empty_container(),
            FlatPrimvars::Own(data) | FlatPrimvars::Composed(data) => data,
        }
    }
}

fn constant_primvars(own: &PrimvarsSchema) -> SmallVec<[(Token, DataSource); 4]> {
    own.names()
        .into_iter()
        .filter_map(|name| {
            let primvar = own.primvar(name)?;
            let interpolation = primvar.interpolation()?.value(0.0).ok()?;
            (interpolation == tokens().constant)
                .then(|| (name, DataSource::Container(primvar.container().clone())))
        })
        .collect()
}

/// `materialBindings`: per purpose, the nearest binding up the hierarchy unless an ancestor's
/// is `strongerThanDescendants` (the topmost such wins).
pub(super) struct MaterialBindings;

impl Inherited for MaterialBindings {
    type Opinion = SmallVec<[Binding; 2]>;
    /// The resolved bindings passed to children.
    type Passed = Arc<[Binding]>;
    type Output = Option<DataSource>;

    fn unset() -> Arc<[Binding]> {
        Arc::from(Vec::new())
    }
    fn read(data: Option<&ContainerHandle>) -> SmallVec<[Binding; 2]> {
        let mut own = SmallVec::new();
        let Some(schema) = data.and_then(MaterialBindingsSchema::from_prim) else {
            return own;
        };
        for purpose in schema.names() {
            let Some(binding) = schema.binding(purpose) else {
                continue;
            };
            let Some(target) = binding.path().and_then(|p| p.value(0.0).ok()) else {
                continue;
            };
            own.push((purpose, target, binding.is_stronger_than_descendants()));
        }
        own
    }
    fn inherit(
        inner: &Inner,
        _: &Path,
        above: &Arc<[Binding]>,
        own: SmallVec<[Binding; 2]>,
    ) -> (Arc<[Binding]>, Option<DataSource>) {
        let resolved = if own.is_empty() {
            above.clone()
        } else {
            let mut next: Vec<Binding> = above.to_vec();
            for (purpose, target, strong) in own {
                match next.iter_mut().find(|(p, _, _)| *p == purpose) {
                    // The topmost strongerThanDescendants binding wins over everything below.
                    Some(existing) if existing.2 => {}
                    Some(existing) => *existing = (purpose, target, strong),
                    None => next.push((purpose, target, strong)),
                }
            }
            Arc::from(next)
        };
        let data = inner.bindings_data_source(&resolved);
        (resolved, data)
    }
    fn cached_passed(_: &Worlds, entry: &Entry) -> Option<Arc<[Binding]>> {
        entry.others()?.bindings.as_ref().map(|v| v.0.clone())
    }
    fn cached_output(_: &Worlds, entry: &Entry) -> Option<Option<DataSource>> {
        entry.others()?.bindings.as_ref().map(|v| v.1.clone())
    }
    fn store(
        _: &mut Worlds,
        entry: &mut Entry,
        passed: Arc<[Binding]>,
        output: Option<DataSource>,
    ) {
        entry.others_mut().bindings = Some((passed, output));
    }
}

impl Contained for MaterialBindings {
    fn data_source(output: Option<DataSource>) -> DataSource {
        output.unwrap_or_else(empty_container)
    }
}

impl Inner {
    /// The shared container of `resolved` (built once per distinct set).
    fn bindings_data_source(&self, resolved: &Arc<[Binding]>) -> Option<DataSource> {
        if resolved.is_empty() {
            return None;
        }
        if let Some(shared) = read(&self.bindings).sets.get(resolved) {
            return Some(shared.clone());
        }
        let built = bindings_data_source(resolved);
        Some(write(&self.bindings).share(resolved, built))
    }
}

fn bindings_data_source(resolved: &[Binding]) -> DataSource {
    let entries = resolved.iter().map(|(purpose, target, strong)| {
        let mut builder = MaterialBindingSchema::builder().path(target.clone());
        if *strong {
            builder = builder.binding_strength(tokens().stronger_than_descendants);
        }
        (*purpose, DataSource::Container(builder.build()))
    });
    RetainedContainer::data_source(entries)
}
