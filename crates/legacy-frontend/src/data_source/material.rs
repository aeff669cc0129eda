//! A material network as the `material` container: built once per container handed out, from
//! one `material_resource` call.

use hydra_core::data_source::retained::{RetainedContainer, RetainedSampled, RetainedVector};
use hydra_core::data_source::{ContainerHandle, DataSource};
use hydra_core::legacy::scene_delegate;
use hydra_core::schema::{
    MaterialConnectionSchema, MaterialNetworkSchema, MaterialNodeSchema, MaterialSchema,
};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;

pub(super) fn material(network: Option<scene_delegate::MaterialNetwork>) -> ContainerHandle {
    let Some(network) = network else {
        return RetainedContainer::empty();
    };
    let connection = |node: Token, output: Token| {
        MaterialConnectionSchema::builder()
            .upstream_node_path(node)
            .upstream_node_output_name(output)
            .build()
    };
    let nodes = network.nodes.iter().map(|node| {
        let parameters = node.parameters.iter().map(|(name, value)| {
            (
                *name,
                RetainedContainer::data_source([(
                    tokens().value,
                    RetainedSampled::data_source(value.clone()),
                )]),
            )
        });
        let connections = node.connections.iter().map(|(input, upstream, output)| {
            (
                *input,
                RetainedVector::data_source(vec![DataSource::Container(connection(
                    *upstream, *output,
                ))]),
            )
        });
        let built = MaterialNodeSchema::builder()
            .node_identifier(node.identifier)
            .parameters(RetainedContainer::handle(parameters))
            .input_connections(RetainedContainer::handle(connections))
            .build();
        (node.name, DataSource::Container(built))
    });
    let terminals = network.terminals.iter().map(|(terminal, node, output)| {
        (*terminal, DataSource::Container(connection(*node, *output)))
    });
    let built = MaterialNetworkSchema::builder()
        .nodes(RetainedContainer::handle(nodes))
        .terminals(RetainedContainer::handle(terminals))
        .build();
    MaterialSchema::builder()
        .network(tokens().empty, built)
        .build()
}
