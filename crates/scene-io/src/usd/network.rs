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
use rustc_hash::FxHashSet;

use super::source::{self, PrimRef, Source, split};
use super::values::{convert, text};

/// Connection hops followed before a chain is taken for a cycle.
const MAX_HOPS: usize = 64;

/// Where a shader input or a terminal gets its value.
enum Producer {
    /// A shader's output: (shader prim, output name without `outputs:`).
    Output(UsdPath, String),
    /// A value (of the attribute itself or of an interface input it connects to).
    Value(UsdValue),
    /// Nothing: unconnected and no value, or a connection to nothing usable.
    Nothing,
}

fn is_shader(source: &dyn Source, prim: &UsdPath) -> bool {
    source.type_name(prim) == "Shader"
}

/// Follows `attribute`'s connections to what produces its value.
fn resolve(source: &dyn Source, attribute: &UsdPath, warn: &mut impl FnMut(String)) -> Producer {
    let mut at = attribute.clone();
    for _ in 0..MAX_HOPS {
        let Some(upstream) = source.connections(&at).into_iter().next() else {
            return source
                .default(&at)
                .map_or(Producer::Nothing, Producer::Value);
        };
        let Some((prim, property)) = split(&upstream) else {
            warn(format!("{at} connects to {upstream}, not a property"));
            return Producer::Nothing;
        };
        if let Some(output) = property.strip_prefix("outputs:")
            && is_shader(source, &prim)
        {
            return Producer::Output(prim, output.to_owned());
        }
        at = upstream;
    }
    warn(format!(
        "{attribute}: connections loop (more than {MAX_HOPS} hops)"
    ));
    Producer::Nothing
}

/// The network of the material at `material`, or `None` if no terminal reaches a shader.
pub(super) fn network_of(
    source: &dyn Source,
    material: &UsdPath,
    warn: &mut impl FnMut(String),
) -> Option<MaterialNetwork> {
    let mut network = MaterialNetwork::default();
    let mut queue: Vec<UsdPath> = Vec::new();
    for terminal in ["surface", "displacement", "volume"] {
        let Some(attribute) = source::property(material, &format!("outputs:{terminal}")) else {
            continue;
        };
        if let Producer::Output(shader, output) = resolve(source, &attribute, warn) {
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
        let prim = PrimRef::new(source, shader.clone());
        let identifier = prim
            .default("info:id")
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
        for property in prim.properties() {
            let Some(input) = property.strip_prefix("inputs:") else {
                continue;
            };
            let Some(attribute) = source::property(&shader, property) else {
                continue;
            };
            let input = Token::new(input);
            match resolve(source, &attribute, warn) {
                Producer::Output(upstream, output) => {
                    node.connections.push((
                        input,
                        Token::new(&upstream.to_string()),
                        Token::new(&output),
                    ));
                    queue.push(upstream);
                }
                Producer::Value(value) => match convert(&value) {
                    Some(value) => node.parameters.push((input, value)),
                    None => warn(format!(
                        "{name}: input {input} has a value of a kind not modelled"
                    )),
                },
                Producer::Nothing => {
                    if let Some(value) = prim.default(property).as_ref().and_then(convert) {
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
