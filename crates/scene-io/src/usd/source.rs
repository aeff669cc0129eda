//! Where extraction reads a USD scene from: a [`Source`] answers the few questions the store
//! needs (types, properties, authored defaults, time samples, metadata, targets, connections,
//! the traversal and collection membership), keyed by USD paths.
//!
//! Two sources: [`StageSource`] asks openusd's composed stage (any file, every arc), and
//! [`LayerSource`] reads a single layer's specs directly, used when the file has no
//! composition arc at all. The second exists for speed: openusd's stage resolves each field
//! through its instancing and prim-index caches, keyed by path text, at a cost that grows with
//! path depth (about 9 ms per prim in a 1000-deep chain); a layer answers from one spec lookup.
//! For an arc-free layer both give the same store (tested on every scene of the repository).

use openusd::sdf::{self, AbstractData, Path as UsdPath, Value as UsdValue};
use openusd::usd::{Collection, PrimPredicate, Stage};

use hydra_core::path::Path;

use crate::scene::Warning;

/// What extraction reads; see the module docs. Property arguments are property paths
/// (`/A/B.xformOp:translate`).
pub(super) trait Source {
    /// The prims of the default traversal (active, defined, loaded, not abstract), pre-order.
    fn traverse(&self) -> Result<Vec<UsdPath>, String>;
    /// The prim's type name (`Xform`, `Mesh`), empty for a typeless prim.
    fn type_name(&self, prim: &UsdPath) -> String;
    /// The prim's property names, attributes and relationships.
    fn properties(&self, prim: &UsdPath) -> Vec<String>;
    /// The authored default value of an attribute.
    fn default(&self, property: &UsdPath) -> Option<UsdValue>;
    /// The authored time samples of an attribute, sorted by time.
    fn time_samples(&self, property: &UsdPath) -> Vec<(f64, UsdValue)>;
    /// The value type of an attribute (`float3`, `color3f[]`).
    fn value_type(&self, property: &UsdPath) -> String;
    /// A metadata field of a property (`interpolation`, `bindMaterialAs`).
    fn metadata(&self, property: &UsdPath, key: &str) -> Option<UsdValue>;
    /// A relationship's targets.
    fn targets(&self, property: &UsdPath) -> Vec<UsdPath>;
    /// An attribute's connections.
    fn connections(&self, property: &UsdPath) -> Vec<UsdPath>;
    /// For each of `paths`, whether it is a member of collection `name` of prim `owner`.
    fn members(&self, owner: &UsdPath, name: &str, paths: &[UsdPath]) -> Result<Vec<bool>, String>;
    /// The composition errors met so far, as warnings on the prim they arose at.
    fn composition_warnings(&self) -> Vec<Warning>;
}

/// `prim.name` as a property path.
pub(super) fn property(prim: &UsdPath, name: &str) -> Option<UsdPath> {
    prim.append_property(name).ok()
}

/// The child `name` of prim `parent`.
fn child(parent: &UsdPath, name: &str) -> Option<UsdPath> {
    let parent = parent.to_string();
    let separator = if parent.ends_with('/') { "" } else { "/" };
    UsdPath::new(&format!("{parent}{separator}{name}")).ok()
}

/// The prim and property name of a property path.
pub(super) fn split(path: &UsdPath) -> Option<(UsdPath, String)> {
    let text = path.to_string();
    let (prim, property) = text.rsplit_once('.')?;
    Some((UsdPath::new(prim).ok()?, property.to_owned()))
}

/// openusd's composed stage.
pub(super) struct StageSource {
    stage: Stage,
}

impl StageSource {
    pub(super) fn new(stage: Stage) -> StageSource {
        StageSource { stage }
    }
}

impl Source for StageSource {
    fn traverse(&self) -> Result<Vec<UsdPath>, String> {
        let mut paths = Vec::new();
        self.stage
            .traverse(PrimPredicate::DEFAULT, |path| paths.push(path.clone()))
            .map_err(|error| format!("{error:#}"))?;
        Ok(paths)
    }

    fn type_name(&self, prim: &UsdPath) -> String {
        let prim = self.stage.prim(prim.clone());
        prim.type_name()
            .ok()
            .flatten()
            .map(|t| t.to_string())
            .unwrap_or_default()
    }

    fn properties(&self, prim: &UsdPath) -> Vec<String> {
        let prim = self.stage.prim(prim.clone());
        prim.property_names()
            .unwrap_or_default()
            .into_iter()
            .map(|t| t.to_string())
            .collect()
    }

    fn default(&self, property: &UsdPath) -> Option<UsdValue> {
        self.stage
            .attribute(property.clone())
            .get::<UsdValue>()
            .ok()
            .flatten()
    }

    fn time_samples(&self, property: &UsdPath) -> Vec<(f64, UsdValue)> {
        let attribute = self.stage.attribute(property.clone());
        attribute.time_samples().ok().flatten().unwrap_or_default()
    }

    fn value_type(&self, property: &UsdPath) -> String {
        let attribute = self.stage.attribute(property.clone());
        attribute
            .type_name()
            .ok()
            .flatten()
            .map(|t| t.to_string())
            .unwrap_or_default()
    }

    fn metadata(&self, property: &UsdPath, key: &str) -> Option<UsdValue> {
        // A relationship's metadata is read through an attribute handle of its path (openusd
        // 0.6 has no relationship metadata getter).
        let attribute = self.stage.attribute(property.clone());
        attribute.get_metadata::<UsdValue>(key).ok().flatten()
    }

    fn targets(&self, property: &UsdPath) -> Vec<UsdPath> {
        self.stage
            .relationship(property.clone())
            .targets()
            .unwrap_or_default()
    }

    fn connections(&self, property: &UsdPath) -> Vec<UsdPath> {
        self.stage
            .attribute(property.clone())
            .connections()
            .unwrap_or_default()
    }

    fn members(&self, owner: &UsdPath, name: &str, paths: &[UsdPath]) -> Result<Vec<bool>, String> {
        let query = Collection::new(owner.clone(), name.to_owned())
            .compute_membership_query(&self.stage)
            .map_err(|error| format!("{error:#}"))?;
        Ok(paths
            .iter()
            .map(|path| query.is_path_included(path))
            .collect())
    }

    fn composition_warnings(&self) -> Vec<Warning> {
        self.stage
            .composition_errors()
            .into_iter()
            .map(|error| Warning {
                path: site_of(&error),
                message: format!("composition: {error}"),
            })
            .collect()
    }
}

/// The prim a composition error arose at (the pseudo-root for layer-level errors).
fn site_of(error: &openusd::pcp::Error) -> Path {
    use openusd::pcp::Error as E;
    let site = match error {
        E::UnresolvedLayer { site_path, .. }
        | E::MalformedLayer { site_path, .. }
        | E::MutedAssetPath { site_path, .. }
        | E::InvalidPrimPath { site_path, .. }
        | E::UnresolvedPrimPath { site_path, .. }
        | E::MissingDefaultPrim { site_path, .. } => site_path.to_string(),
        _ => return Path::root(),
    };
    Path::parse(&site).unwrap_or_else(|_| Path::root())
}

/// Fields that make a layer compose with others (or with itself): a layer with none of them
/// on any spec reads the same directly as through a stage.
const ARC_FIELDS: [&str; 9] = [
    "references",
    "payload",
    "inherits",
    "inheritPaths",
    "specializes",
    "variantSetNames",
    "variantSelection",
    "relocates",
    "clips",
];

/// One layer's specs, read directly; see the module docs.
pub(super) struct LayerSource {
    data: Box<dyn AbstractData>,
}

impl LayerSource {
    /// The layer, if it composes with nothing: no sublayers and no arc on any prim.
    pub(super) fn arc_free(data: Box<dyn AbstractData>) -> Option<LayerSource> {
        let root = UsdPath::abs_root();
        if data.has_field(&root, "subLayers")
            && !matches!(data.try_field(&root, "subLayers"), Ok(Some(v)) if matches!(v.as_ref(), UsdValue::StringVec(s) if s.is_empty()))
        {
            return None;
        }
        let composes = data.spec_paths().iter().any(|path| {
            data.spec_type(path) == Some(sdf::SpecType::Prim)
                && ARC_FIELDS.iter().any(|field| data.has_field(path, field))
        });
        (!composes).then_some(LayerSource { data })
    }

    fn field(&self, path: &UsdPath, field: &str) -> Option<UsdValue> {
        self.data
            .try_field(path, field)
            .ok()
            .flatten()
            .map(|v| v.into_owned())
    }

    fn tokens(&self, path: &UsdPath, field: &str) -> Vec<String> {
        match self.field(path, field) {
            Some(UsdValue::TokenVec(names)) => names.iter().map(|t| t.to_string()).collect(),
            Some(UsdValue::StringVec(names)) => names,
            _ => Vec::new(),
        }
    }

    fn paths(&self, path: &UsdPath, field: &str) -> Vec<UsdPath> {
        match self.field(path, field) {
            Some(UsdValue::PathListOp(op)) if op.explicit => op.explicit_items,
            Some(UsdValue::PathListOp(op)) => {
                let mut items: Vec<UsdPath> = op.prepended_items;
                items.extend(op.added_items);
                items.extend(op.appended_items);
                items.retain(|item| !op.deleted_items.contains(item));
                items
            }
            Some(UsdValue::PathVec(paths)) => paths,
            _ => Vec::new(),
        }
    }
}

impl Source for LayerSource {
    fn traverse(&self) -> Result<Vec<UsdPath>, String> {
        // Depth first in `primChildren` order, pruning what the default predicate rejects: an
        // `over` (not defined), a `class` (abstract), `active = false`.
        let mut out = Vec::new();
        let mut stack: Vec<UsdPath> = Vec::new();
        let children = |parent: &UsdPath| -> Vec<UsdPath> {
            self.tokens(parent, "primChildren")
                .iter()
                .rev()
                .filter_map(|name| child(parent, name))
                .collect()
        };
        stack.extend(children(&UsdPath::abs_root()));
        while let Some(prim) = stack.pop() {
            let defined = matches!(
                self.field(&prim, "specifier"),
                Some(UsdValue::Specifier(sdf::Specifier::Def))
            );
            let active = !matches!(self.field(&prim, "active"), Some(UsdValue::Bool(false)));
            if !defined || !active {
                continue;
            }
            stack.extend(children(&prim));
            out.push(prim);
        }
        Ok(out)
    }

    fn type_name(&self, prim: &UsdPath) -> String {
        match self.field(prim, "typeName") {
            Some(UsdValue::Token(t)) => t.to_string(),
            Some(UsdValue::String(s)) => s,
            _ => String::new(),
        }
    }

    fn properties(&self, prim: &UsdPath) -> Vec<String> {
        self.tokens(prim, "propertyChildren")
    }

    fn default(&self, property: &UsdPath) -> Option<UsdValue> {
        self.field(property, "default")
            .filter(|v| !matches!(v, UsdValue::ValueBlock))
    }

    fn time_samples(&self, property: &UsdPath) -> Vec<(f64, UsdValue)> {
        match self.field(property, "timeSamples") {
            Some(UsdValue::TimeSamples(mut samples)) => {
                samples.sort_by(|a, b| a.0.total_cmp(&b.0));
                samples
            }
            _ => Vec::new(),
        }
    }

    fn value_type(&self, property: &UsdPath) -> String {
        self.type_name(property)
    }

    fn metadata(&self, property: &UsdPath, key: &str) -> Option<UsdValue> {
        self.field(property, key)
    }

    fn targets(&self, property: &UsdPath) -> Vec<UsdPath> {
        self.paths(property, "targetPaths")
    }

    fn connections(&self, property: &UsdPath) -> Vec<UsdPath> {
        self.paths(property, "connectionPaths")
    }

    fn members(&self, owner: &UsdPath, name: &str, paths: &[UsdPath]) -> Result<Vec<bool>, String> {
        // USD's membership rule for a collection of includes and excludes: the nearest
        // include or exclude at or above a path decides; `explicitOnly` takes the listed
        // paths alone; `expandPrims` (the fallback) takes their descendants too.
        let at = |suffix: &str| property(owner, &format!("collection:{name}:{suffix}"));
        let relationship = |suffix: &str| at(suffix).map(|p| self.targets(&p)).unwrap_or_default();
        let includes = relationship("includes");
        let excludes = relationship("excludes");
        if includes
            .iter()
            .any(|p| p.to_string().contains(".collection:"))
        {
            return Err(format!(
                "collection {name} includes another collection (not modelled)"
            ));
        }
        let rule = at("expansionRule").and_then(|p| self.default(&p));
        let explicit_only =
            matches!(&rule, Some(v) if super::values::text(v) == Some("explicitOnly"));
        let text = |p: &UsdPath| p.to_string();
        let within = |path: &str, root: &str| {
            path == root
                || (path.starts_with(root) && (root == "/" || path[root.len()..].starts_with('/')))
        };
        Ok(paths
            .iter()
            .map(|path| {
                let path = text(path);
                let nearest = includes
                    .iter()
                    .map(|p| (text(p), true))
                    .chain(excludes.iter().map(|p| (text(p), false)))
                    .filter(|(root, _)| within(&path, root))
                    .max_by_key(|(root, _)| root.len());
                match nearest {
                    Some((root, true)) => !explicit_only || root == path,
                    _ => false,
                }
            })
            .collect())
    }

    fn composition_warnings(&self) -> Vec<Warning> {
        Vec::new()
    }
}

/// One prim of a [`Source`], read by property name; its property names are listed once.
pub(super) struct PrimRef<'a> {
    source: &'a dyn Source,
    path: UsdPath,
    properties: std::cell::OnceCell<Vec<String>>,
}

impl<'a> PrimRef<'a> {
    /// The prim at `path` of `source`.
    pub fn new(source: &'a dyn Source, path: UsdPath) -> PrimRef<'a> {
        PrimRef {
            source,
            path,
            properties: std::cell::OnceCell::new(),
        }
    }

    fn at(&self, name: &str) -> Option<UsdPath> {
        property(&self.path, name)
    }

    /// The prim's type name.
    pub fn type_name(&self) -> String {
        self.source.type_name(&self.path)
    }

    /// Its property names (listed on the first call).
    pub fn properties(&self) -> &[String] {
        self.properties
            .get_or_init(|| self.source.properties(&self.path))
    }

    /// The default value of attribute `name`.
    pub fn default(&self, name: &str) -> Option<UsdValue> {
        self.source.default(&self.at(name)?)
    }

    /// The time samples of attribute `name`.
    pub fn time_samples(&self, name: &str) -> Vec<(f64, UsdValue)> {
        self.at(name)
            .map(|p| self.source.time_samples(&p))
            .unwrap_or_default()
    }

    /// The value type of attribute `name`.
    pub fn value_type(&self, name: &str) -> String {
        self.at(name)
            .map(|p| self.source.value_type(&p))
            .unwrap_or_default()
    }

    /// Metadata `key` of property `name`.
    pub fn metadata(&self, name: &str, key: &str) -> Option<UsdValue> {
        self.source.metadata(&self.at(name)?, key)
    }

    /// The targets of relationship `name`.
    pub fn targets(&self, name: &str) -> Vec<UsdPath> {
        self.at(name)
            .map(|p| self.source.targets(&p))
            .unwrap_or_default()
    }
}
