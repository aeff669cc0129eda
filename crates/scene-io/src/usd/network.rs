//! A material's shading network as UsdImaging builds it for the universal render context:
//! from each terminal output of the material (`outputs:surface`, `outputs:displacement`,
//! `outputs:volume`), connections are followed through node-graph outputs and the material's
//! interface inputs to the shader that produces the value (USD's value-producing attributes);
//! every shader reached is a node named by its prim path, its `inputs:` either a connection to
//! an upstream shader output or a parameter value (an interface input's value where the input
//! is connected to one). Render-context outputs (`outputs:mdl:surface`) are not modelled.

use hydra_core::legacy::{MaterialNetwork, MaterialNode};
use hydra_core::token::Token;
use openusd::sdf::{Path as UsdPath, Value as UsdValue};
use openusd::usd::Stage;
use rustc_hash::FxHashSet;

use super::values::{convert, text};

/// Connection hops followed before a chain is taken for a cycle.
const MAX_HOPS: usize = 64;

/// Where a shader input or a terminal gets its value.
enum Source {
    /// A shader's output: (shader prim, output name without `outputs:`).
    Output(UsdPath, String),
    /// A value (of the attribute itself or of an interface input it connects to).
    Value(UsdValue),
    /// Nothing: unconnected and no value, or a connection to nothing usable.
    Nothing,
}

fn split(path: &UsdPath) -> Option<(UsdPath, String)> {
    let text = path.to_string();
    let (prim, property) = text.rsplit_once('.')?;
    Some((UsdPath::new(prim).ok()?, property.to_owned()))
}

fn is_shader(stage: &Stage, prim: &UsdPath) -> bool {
    stage
        .prim(prim.clone())
        .type_name()
        .ok()
        .flatten()
        .is_some_and(|t| t.as_str() == "Shader")
}

/// Follows `attribute`'s connections to what produces its value.
fn resolve(stage: &Stage, attribute: &UsdPath, warn: &mut impl FnMut(String)) -> Source {
    let mut at = attribute.clone();
    for _ in 0..MAX_HOPS {
        let handle = stage.attribute(at.clone());
        let Some(source) = handle.connections().ok().and_then(|c| c.into_iter().next()) else {
            return handle
                .get::<UsdValue>()
                .ok()
                .flatten()
                .map_or(Source::Nothing, Source::Value);
        };
        let Some((prim, property)) = split(&source) else {
            warn(format!("{at} connects to {source}, not a property"));
            return Source::Nothing;
        };
        if let Some(output) = property.strip_prefix("outputs:")
            && is_shader(stage, &prim)
        {
            return Source::Output(prim, output.to_owned());
        }
        at = source;
    }
    warn(format!(
        "{attribute}: connections loop (more than {MAX_HOPS} hops)"
    ));
    Source::Nothing
}

/// The network of the material at `material`, or `None` if no terminal reaches a shader.
pub(super) fn network_of(
    stage: &Stage,
    material: &UsdPath,
    warn: &mut impl FnMut(String),
) -> Option<MaterialNetwork> {
    let mut network = MaterialNetwork::default();
    let mut queue: Vec<UsdPath> = Vec::new();
    for terminal in ["surface", "displacement", "volume"] {
        let Ok(attribute) = UsdPath::new(&format!("{material}.outputs:{terminal}")) else {
            continue;
        };
        if let Source::Output(shader, output) = resolve(stage, &attribute, warn) {
            network.terminals.push((
                Token::new(terminal),
                Token::new(&shader.to_string()),
                Token::new(&output),
            ));
            queue.push(shader);
        }
    }
    let mut seen: FxHashSet<String> = FxHashSet::default();
    while let Some(shader) = queue.pop() {
        let name = shader.to_string();
        if !seen.insert(name.clone()) {
            continue;
        }
        let prim = stage.prim(shader.clone());
        let identifier = prim
            .attribute("info:id")
            .get::<UsdValue>()
            .ok()
            .flatten()
            .and_then(|v| text(&v).map(Token::new));
        let identifier = identifier.unwrap_or_else(|| {
            warn(format!(
                "shader {name} has no info:id (source-asset and source-code shaders are not modelled)"
            ));
            Token::empty()
        });
        let mut node = MaterialNode {
            name: Token::new(&name),
            identifier,
            parameters: Vec::new(),
            connections: Vec::new(),
        };
        for attribute in prim.attributes().unwrap_or_default() {
            let Some((_, property)) = split(attribute.path()) else {
                continue;
            };
            let Some(input) = property.strip_prefix("inputs:") else {
                continue;
            };
            let input = Token::new(input);
            match resolve(stage, attribute.path(), warn) {
                Source::Output(upstream, output) => {
                    node.connections.push((
                        input,
                        Token::new(&upstream.to_string()),
                        Token::new(&output),
                    ));
                    queue.push(upstream);
                }
                Source::Value(value) => match convert(&value) {
                    Some(value) => node.parameters.push((input, value)),
                    None => warn(format!(
                        "{name}: input {input} has a value of a kind not modelled"
                    )),
                },
                Source::Nothing => {
                    if let Some(value) = attribute
                        .get::<UsdValue>()
                        .ok()
                        .flatten()
                        .as_ref()
                        .and_then(convert)
                    {
                        node.parameters.push((input, value));
                    }
                }
            }
        }
        // USD lists properties by name (a text layer keeps authored order in openusd).
        node.parameters
            .sort_by(|a, b| a.0.as_str().cmp(b.0.as_str()));
        node.connections
            .sort_by(|a, b| a.0.as_str().cmp(b.0.as_str()));
        network.nodes.push(node);
    }
    network
        .nodes
        .sort_by(|a, b| a.name.as_str().cmp(b.name.as_str()));
    (!network.terminals.is_empty()).then_some(network)
}
