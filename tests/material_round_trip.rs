//! A material network survives emulation: a legacy delegate's `material_resource`, through the
//! frontend, the standard filters and the backend's adapter, comes back equal, node
//! connections and terminals included (they used to arrive empty).

use hydra::core::legacy::{MaterialNetwork, MaterialNode, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::sync::Arc;
use hydra::core::testing::t;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::testing::ReferencePipeline;

fn network() -> MaterialNetwork {
    MaterialNetwork {
        nodes: vec![
            MaterialNode {
                name: t("Texture"),
                identifier: t("UsdUVTexture"),
                parameters: vec![(t("file"), Value::Token(t("wood.png")))],
                connections: vec![(t("st"), t("Reader"), t("result"))],
            },
            MaterialNode {
                name: t("Reader"),
                identifier: t("UsdPrimvarReader_float2"),
                parameters: vec![(t("varname"), Value::Token(t("st")))],
                connections: Vec::new(),
            },
            MaterialNode {
                name: t("Surface"),
                identifier: t("UsdPreviewSurface"),
                parameters: vec![(t("roughness"), Value::Float(0.25))],
                connections: vec![
                    (t("diffuseColor"), t("Texture"), t("rgb")),
                    (t("opacity"), t("Texture"), t("a")),
                ],
            },
        ],
        terminals: vec![(t("surface"), t("Surface"), t("surface"))],
    }
}

struct Looks;

impl SceneDelegate for Looks {
    fn material_resource(&self, _id: &Path) -> Option<MaterialNetwork> {
        Some(network())
    }
}

#[test]
fn material_connections_survive_emulation() {
    let pipeline = ReferencePipeline::new();
    let id = Path::parse("/Looks/Wood").unwrap();
    let delegate: Arc<dyn SceneDelegate> = Arc::new(Looks);
    pipeline
        .front()
        .insert_sprim(tokens().material, delegate, id.clone())
        .unwrap();
    let emulated = pipeline
        .back()
        .scene_delegate()
        .material_resource(&id)
        .unwrap();
    let sorted = |mut network: MaterialNetwork| {
        network.nodes.sort_by_key(|n| n.name.as_str());
        for node in &mut network.nodes {
            node.parameters.sort_by_key(|p| p.0.as_str());
            node.connections.sort_by_key(|c| c.0.as_str());
        }
        network
    };
    assert_eq!(sorted(emulated), sorted(network()));
}

#[test]
fn the_fidelity_law_holds_for_this_delegate() {
    use hydra::conformance::{PrimToCheck, check};
    use hydra::core::legacy::PrimClass;
    let id = Path::parse("/Looks/Wood").unwrap();
    let report = check(
        Arc::new(Looks),
        &[PrimToCheck::new(PrimClass::Sprim, tokens().material, id)],
    )
    .unwrap();
    assert!(report.is_faithful(), "{:?}", report.findings);
    assert_eq!(report.compared, 1);
}
