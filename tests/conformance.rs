//! The emulation fidelity law over random legacy delegates: for 256 generated delegates per run
//! (random prim types of every class, mesh and curve topologies, primvars of every
//! interpolation, indexed primvars, time samples, materials with connections, instancers,
//! cameras, lights, NaN and infinite values), `hydra::conformance::check` finds no method whose
//! emulated answer differs from the delegate's, and reports exactly the primvars a delegate
//! serves without describing them. The delegates of the other tests are checked too.

use hydra::core::testing::t;
use std::collections::BTreeMap;

use hydra::conformance::{self, FindingKind, PrimToCheck};
use hydra::core::legacy::scene_delegate::interpolations;
use hydra::prelude::*;
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct Primvar {
    name: Token,
    interpolation: Token,
    role: Token,
    /// Samples of the values (the unique values when indexed).
    samples: Vec<(f32, Value)>,
    indices: Option<Arc<[i32]>>,
}

#[derive(Clone, Debug)]
struct Data {
    class: PrimClass,
    ty: Token,
    transforms: Vec<(f32, DMat4)>,
    extent: Option<(DVec3, DVec3)>,
    visible: bool,
    double_sided: bool,
    render_tag: Token,
    material: Option<Path>,
    instancer: Option<Path>,
    topology: MeshTopology,
    curves: BasisCurvesTopology,
    primvars: Vec<Primvar>,
    /// A well-known primvar served but left out of the descriptors.
    undescribed: Option<Token>,
    params: Vec<(Token, Value)>,
    network: Option<MaterialNetwork>,
    prototypes: Vec<(Path, Arc<[i32]>)>,
}

#[derive(Debug, Default)]
struct Random {
    prims: BTreeMap<Path, Data>,
}

impl Random {
    fn data(&self, id: &Path) -> Option<&Data> {
        self.prims.get(id)
    }
    fn primvar(&self, id: &Path, key: Token) -> Option<&Primvar> {
        self.data(id)?.primvars.iter().find(|p| p.name == key)
    }
}

impl SceneDelegate for Random {
    fn transform(&self, id: &Path) -> DMat4 {
        self.data(id)
            .map_or(DMat4::IDENTITY, |d| at_zero(&d.transforms))
    }
    fn sample_transform(&self, id: &Path) -> Vec<(f32, DMat4)> {
        self.data(id)
            .map_or_else(|| vec![(0.0, DMat4::IDENTITY)], |d| d.transforms.clone())
    }
    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        self.data(id)
            .map(|d| d.topology.clone())
            .unwrap_or_default()
    }
    fn basis_curves_topology(&self, id: &Path) -> BasisCurvesTopology {
        self.data(id).map(|d| d.curves.clone()).unwrap_or_default()
    }
    fn extent(&self, id: &Path) -> Option<(DVec3, DVec3)> {
        self.data(id)?.extent
    }
    fn visible(&self, id: &Path) -> bool {
        self.data(id).is_none_or(|d| d.visible)
    }
    fn double_sided(&self, id: &Path) -> bool {
        self.data(id).is_some_and(|d| d.double_sided)
    }
    fn render_tag(&self, id: &Path) -> Token {
        self.data(id).map_or(tokens().geometry, |d| d.render_tag)
    }
    fn material_id(&self, id: &Path) -> Option<Path> {
        self.data(id)?.material.clone()
    }
    fn instancer_id(&self, id: &Path) -> Option<Path> {
        self.data(id)?.instancer.clone()
    }
    fn instancer_prototypes(&self, id: &Path) -> Vec<Path> {
        self.data(id)
            .map(|d| d.prototypes.iter().map(|(p, _)| p.clone()).collect())
            .unwrap_or_default()
    }
    fn instance_indices(&self, id: &Path, prototype: &Path) -> Arc<[i32]> {
        self.data(id)
            .and_then(|d| d.prototypes.iter().find(|(p, _)| p == prototype))
            .map_or_else(|| Arc::from(Vec::new()), |(_, i)| i.clone())
    }
    fn get(&self, id: &Path, key: Token) -> Value {
        if let Some(data) = self.data(id)
            && data.undescribed == Some(key)
        {
            return Value::Float(1.0);
        }
        // An indexed primvar answers its flattened values, as UsdImaging's delegate does.
        self.primvar(id, key)
            .map_or(Value::Empty, |p| match &p.indices {
                Some(indices) => at_zero(&p.samples).gather(indices).unwrap_or_default(),
                None => at_zero(&p.samples),
            })
    }
    fn sample_primvar(&self, id: &Path, key: Token) -> Vec<(f32, Value)> {
        match self.primvar(id, key).filter(|p| p.indices.is_none()) {
            Some(primvar) => primvar.samples.clone(),
            None => vec![(0.0, self.get(id, key))],
        }
    }
    fn indexed_primvar(&self, id: &Path, key: Token) -> Option<(Value, Arc<[i32]>)> {
        let primvar = self.primvar(id, key)?;
        Some((at_zero(&primvar.samples), primvar.indices.clone()?))
    }
    fn primvar_descriptors(&self, id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        self.data(id)
            .map(|d| {
                d.primvars
                    .iter()
                    .filter(|p| p.interpolation == interpolation)
                    .map(|p| PrimvarDescriptor {
                        name: p.name,
                        interpolation: p.interpolation,
                        role: p.role,
                        indexed: p.indices.is_some(),
                    })
                    .collect()
            })
            .unwrap_or_default()
    }
    fn camera_param(&self, id: &Path, name: Token) -> Value {
        self.param(id, name)
    }
    fn light_param(&self, id: &Path, name: Token) -> Value {
        self.param(id, name)
    }
    fn material_resource(&self, id: &Path) -> Option<MaterialNetwork> {
        self.data(id)?.network.clone()
    }
}

/// The sample at shutter offset 0: what the unsampled methods answer.
fn at_zero<T: Clone>(samples: &[(f32, T)]) -> T {
    samples
        .iter()
        .find(|(offset, _)| *offset == 0.0)
        .unwrap_or(&samples[0])
        .1
        .clone()
}

impl Random {
    fn param(&self, id: &Path, name: Token) -> Value {
        self.data(id)
            .and_then(|d| d.params.iter().find(|(n, _)| *n == name))
            .map_or(Value::Empty, |(_, v)| v.clone())
    }
}

/// Finite numbers mostly, NaN and the infinities sometimes.
fn number() -> BoxedStrategy<f64> {
    prop_oneof![
        8 => -1e6f64..1e6,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(-0.0),
    ]
    .boxed()
}

fn matrix() -> BoxedStrategy<DMat4> {
    // A vector, not an array strategy: sixteen inline value trees overflow a debug stack.
    prop::collection::vec(number(), 16)
        .prop_map(|m| DMat4::from_cols_slice(&m))
        .boxed()
}

fn samples<T: Clone + std::fmt::Debug + 'static>(
    value: impl Strategy<Value = T> + Clone,
) -> impl Strategy<Value = Vec<(f32, T)>> {
    prop_oneof![
        value.clone().prop_map(|v| vec![(0.0, v)]),
        (value.clone(), value.clone(), value).prop_map(|(a, b, c)| vec![
            (-0.25, a),
            (0.0, b),
            (0.5, c)
        ]),
    ]
}

fn primvar_value(interpolation: usize, count: usize) -> BoxedStrategy<Value> {
    match interpolation {
        // constant
        0 => prop_oneof![
            number().prop_map(|x| Value::Float(x as f32)),
            (number(), number(), number())
                .prop_map(|(x, y, z)| Value::Vec3f(Vec3::new(x as f32, y as f32, z as f32))),
            Just(Value::Token(t("red"))),
        ]
        .boxed(),
        _ => prop::collection::vec((number(), number(), number()), count..=count)
            .prop_map(|v| {
                Value::from(
                    v.into_iter()
                        .map(|(x, y, z)| Vec3::new(x as f32, y as f32, z as f32))
                        .collect::<Vec<_>>(),
                )
            })
            .boxed(),
    }
}

fn primvar(index: usize) -> impl Strategy<Value = Primvar> {
    (0usize..6, 1usize..5, any::<bool>(), any::<bool>()).prop_flat_map(
        move |(interpolation, count, indexed, animated)| {
            let values = primvar_value(interpolation, count);
            let samples = if animated && !indexed {
                samples(values).boxed()
            } else {
                values.prop_map(|v| vec![(0.0, v)]).boxed()
            };
            let indices = prop::collection::vec(0..count as i32, 1..6);
            (samples, indices).prop_map(move |(samples, indices)| {
                let names = [
                    "points",
                    "displayColor",
                    "st",
                    "custom",
                    "normals",
                    "widths",
                ];
                Primvar {
                    name: t(names[index % names.len()]),
                    interpolation: interpolations()[interpolation],
                    role: if index == 0 {
                        t("point")
                    } else {
                        Token::empty()
                    },
                    samples,
                    indices: indexed.then(|| Arc::from(indices)),
                }
            })
        },
    )
}

fn topology() -> impl Strategy<Value = MeshTopology> {
    (
        prop::collection::vec(3i32..6, 0..4),
        prop::sample::select(vec!["", "none", "catmullClark", "loop", "bilinear"]),
        prop::sample::select(vec!["", "rightHanded", "leftHanded"]),
        prop::collection::vec(0i32..3, 0..2),
    )
        .prop_map(|(counts, scheme, orientation, holes)| {
            let total: i32 = counts.iter().sum();
            MeshTopology {
                scheme: t(scheme),
                orientation: t(orientation),
                face_vertex_indices: Arc::from((0..total).map(|i| i % 5).collect::<Vec<_>>()),
                face_vertex_counts: Arc::from(counts),
                hole_indices: Arc::from(holes),
            }
        })
}

fn curves() -> impl Strategy<Value = BasisCurvesTopology> {
    (
        prop::sample::select(vec!["linear", "cubic"]),
        prop::sample::select(vec!["bezier", "bspline", "catmullRom"]),
        prop::sample::select(vec!["nonperiodic", "periodic", "pinned"]),
        prop::collection::vec(2i32..8, 0..4),
        any::<bool>(),
    )
        .prop_map(|(curve_type, basis, wrap, counts, indexed)| {
            let total: i32 = counts.iter().sum();
            BasisCurvesTopology {
                curve_type: t(curve_type),
                basis: t(basis),
                wrap: t(wrap),
                curve_vertex_counts: Arc::from(counts),
                curve_indices: Arc::from(if indexed {
                    (0..total).collect::<Vec<_>>()
                } else {
                    Vec::new()
                }),
            }
        })
}

fn network() -> impl Strategy<Value = MaterialNetwork> {
    (number(), any::<bool>(), any::<bool>()).prop_map(|(roughness, textured, displaced)| {
        let mut nodes = vec![MaterialNode {
            name: t("Surface"),
            identifier: t("UsdPreviewSurface"),
            parameters: vec![(t("roughness"), Value::Float(roughness as f32))],
            connections: Vec::new(),
        }];
        if textured {
            nodes.push(MaterialNode {
                name: t("Texture"),
                identifier: t("UsdUVTexture"),
                parameters: vec![(t("file"), Value::from("wood.png"))],
                connections: Vec::new(),
            });
            nodes[0]
                .connections
                .push((t("diffuseColor"), t("Texture"), t("rgb")));
        }
        let mut terminals = vec![(t("surface"), t("Surface"), t("surface"))];
        if displaced {
            terminals.push((t("displacement"), t("Surface"), t("displacement")));
        }
        MaterialNetwork { nodes, terminals }
    })
}

/// The kinds of prim the generator makes: class, type.
fn kind() -> impl Strategy<Value = (PrimClass, &'static str)> {
    prop::sample::select(vec![
        (PrimClass::Rprim, "mesh"),
        (PrimClass::Rprim, "basisCurves"),
        (PrimClass::Rprim, "points"),
        (PrimClass::Rprim, "sphere"),
        (PrimClass::Rprim, "tetMesh"),
        (PrimClass::Sprim, "camera"),
        (PrimClass::Sprim, "rectLight"),
        (PrimClass::Sprim, "domeLight"),
        (PrimClass::Sprim, "material"),
        (PrimClass::Sprim, "coordSys"),
        (PrimClass::Instancer, "instancer"),
        (PrimClass::Bprim, "renderSettings"),
        (PrimClass::Bprim, "openvdbAsset"),
    ])
}

fn params(class: PrimClass, ty: Token) -> Vec<Token> {
    if class != PrimClass::Sprim {
        return Vec::new();
    }
    if ty == tokens().camera {
        hydra::frontend::data_source::camera_param_names()
    } else {
        hydra::frontend::data_source::light_param_names()
    }
}

fn prim_data() -> BoxedStrategy<Data> {
    (
        kind().boxed(),
        samples(matrix()).boxed(),
        prop::option::of(
            (number(), number()).prop_map(|(a, b)| (DVec3::splat(a), DVec3::splat(b))),
        )
        .boxed(),
        (any::<bool>(), any::<bool>()).boxed(),
        prop::sample::select(vec!["geometry", "render", "proxy", "guide"]).boxed(),
        (prop::option::of(0u8..3), prop::option::of(0u8..2)).boxed(),
        (topology(), curves()).boxed(),
        (0usize..4)
            .prop_flat_map(|n| (0..n).map(|i| primvar(i).boxed()).collect::<Vec<_>>())
            .boxed(),
        prop::option::of(prop::sample::select(vec![
            "normals",
            "displayOpacity",
            "widths",
        ]))
        .boxed(),
        (prop::collection::vec(number(), 12), network()).boxed(),
        prop::collection::vec(prop::collection::vec(0i32..100, 0..5), 0..3).boxed(),
    )
        .prop_map(
            |(
                (class, ty),
                transforms,
                extent,
                (visible, double_sided),
                render_tag,
                (material, instancer),
                (topology, curves),
                mut primvars,
                undescribed,
                (param_values, network),
                prototypes,
            )| {
                let ty = t(ty);
                // One primvar per name: a delegate describes each name once.
                let mut seen = Vec::new();
                primvars.retain(|p| {
                    let fresh = !seen.contains(&p.name);
                    seen.push(p.name);
                    fresh
                });
                let undescribed = undescribed
                    .map(t)
                    .filter(|name| !seen.contains(name) && class != PrimClass::Sprim);
                let params: Vec<(Token, Value)> = params(class, ty)
                    .into_iter()
                    .zip(param_values)
                    .map(|(name, x)| (name, Value::Float(x as f32)))
                    .collect();
                Data {
                    class,
                    ty,
                    transforms,
                    extent,
                    visible,
                    double_sided,
                    render_tag: t(render_tag),
                    material: material.map(|m| Path::parse(&format!("/Looks/M{m}")).unwrap()),
                    instancer: instancer
                        .map(|i| Path::parse(&format!("/Instancers/I{i}")).unwrap()),
                    topology,
                    curves,
                    primvars,
                    undescribed,
                    params,
                    network: Some(network),
                    prototypes: prototypes
                        .into_iter()
                        .enumerate()
                        .map(|(i, indices)| {
                            (
                                Path::parse(&format!("/Protos/P{i}")).unwrap(),
                                Arc::from(indices),
                            )
                        })
                        .collect(),
                }
            },
        )
        .boxed()
}

fn delegate() -> impl Strategy<Value = Random> {
    prop::collection::vec(prim_data(), 1..6).prop_map(|prims| Random {
        prims: prims
            .into_iter()
            .enumerate()
            .map(|(i, data)| (Path::parse(&format!("/World/P{i}")).unwrap(), data))
            .collect(),
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn emulation_answers_every_call_as_the_delegate_does(random in delegate()) {
        let prims: Vec<PrimToCheck> = random
            .prims
            .iter()
            .map(|(id, d)| PrimToCheck::new(d.class, d.ty, id.clone()))
            .collect();
        let expected_undescribed: Vec<(Path, Token)> = random
            .prims
            .iter()
            .filter(|(_, d)| d.class == PrimClass::Rprim || d.class == PrimClass::Instancer)
            .filter_map(|(id, d)| Some((id.clone(), d.undescribed?)))
            .collect();
        let delegate: Arc<dyn SceneDelegate> = Arc::new(random);
        let report = conformance::check(delegate, &prims).unwrap();
        let prims = &prims;
        let mut undescribed = Vec::new();
        for finding in &report.findings {
            match &finding.kind {
                FindingKind::Undescribed { primvar } => undescribed.push((finding.id.clone(), *primvar)),
                FindingKind::Differs { .. } => prop_assert!(false, "{finding}"),
            }
        }
        prop_assert_eq!(undescribed, expected_undescribed);
        let unchecked = |p: &PrimToCheck| p.class == PrimClass::Bprim || p.ty == tokens().coord_sys;
        prop_assert!(report.compared > 0 || prims.iter().all(unchecked));
    }
}

/// A delegate that emulation cannot serve faithfully is caught, with both values.
#[test]
fn a_lost_answer_is_reported_with_both_values() {
    struct Undescribed;
    impl SceneDelegate for Undescribed {
        fn get(&self, _id: &Path, key: Token) -> Value {
            if key == tokens().points {
                Value::from(vec![Vec3::ONE])
            } else {
                Value::Empty
            }
        }
    }
    let id = Path::parse("/World/Mesh").unwrap();
    let report = conformance::check(
        Arc::new(Undescribed),
        &[PrimToCheck::new(
            PrimClass::Rprim,
            tokens().mesh,
            id.clone(),
        )],
    )
    .unwrap();
    assert!(!report.is_faithful());
    assert_eq!(report.findings.len(), 1, "{:#?}", report.findings);
    assert_eq!(
        report.findings[0].kind,
        FindingKind::Undescribed {
            primvar: tokens().points
        }
    );
    assert!(
        report.findings[0]
            .to_string()
            .contains("does not exist downstream")
    );
}
