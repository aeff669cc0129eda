//! The `material` schema: render context → material network.
//!
//! A network holds `nodes` (node name → identifier, parameters, input connections) and
//! `terminals` (terminal name such as `surface` → connection to a node output). The universal
//! render context is the empty token.

use crate::data_source::retained::{RetainedContainer, RetainedSampled, RetainedVector};
use crate::data_source::{ContainerHandle, DataSource, SampledHandle, VectorHandle};
use crate::legacy::MaterialNetwork;
use crate::token::Token;
use crate::tokens::tokens;

crate::schema::map_schema! {
    /// `material`: render context (`""` = universal) → [`MaterialNetworkSchema`].
    MaterialSchema, MaterialSchemaBuilder, locator [material], element MaterialNetworkSchema, get network;
}

crate::schema::schema! {
    /// A material network.
    MaterialNetworkSchema, MaterialNetworkSchemaBuilder;
    /// Node name → node container.
    nodes: any = nodes,
    /// Terminal name → connection container.
    terminals: any = terminals,
}

crate::schema::schema! {
    /// One shading node.
    MaterialNodeSchema, MaterialNodeSchemaBuilder;
    /// The shader identifier (`UsdPreviewSurface`, ...).
    node_identifier: sampled<Token> = node_identifier,
    /// Parameter name → container holding `value`.
    parameters: any = parameters,
    /// Input name → vector of connections.
    input_connections: any = input_connections,
}

crate::schema::schema! {
    /// A connection to a node's output.
    MaterialConnectionSchema, MaterialConnectionSchemaBuilder;
    /// The upstream node's name.
    upstream_node_path: sampled<Token> = upstream_node_path,
    /// The upstream output's name.
    upstream_node_output_name: sampled<Token> = upstream_node_output_name,
}

fn child_container(
    container: Option<crate::data_source::DataSource>,
    name: Token,
) -> Option<ContainerHandle> {
    container?.as_container()?.get(name)?.into_container()
}

impl MaterialSchema {
    /// The `material` container of a legacy network, as the universal render context's
    /// network (retained: built once, nothing read lazily). `None` gives an empty container.
    pub fn from_network(network: Option<&MaterialNetwork>) -> ContainerHandle {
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

    /// The network of the first of `contexts` that has one, else the universal network.
    pub fn network_for(&self, contexts: &[Token]) -> Option<MaterialNetworkSchema> {
        contexts
            .iter()
            .find_map(|&context| self.network(context))
            .or_else(|| self.network(tokens().empty))
    }
}

impl MaterialNetworkSchema {
    /// The node called `name`.
    pub fn node(&self, name: Token) -> Option<MaterialNodeSchema> {
        child_container(self.nodes(), name).map(MaterialNodeSchema::new)
    }

    /// The connection of terminal `name` (`surface`, `displacement`, `volume`).
    pub fn terminal(&self, name: Token) -> Option<MaterialConnectionSchema> {
        child_container(self.terminals(), name).map(MaterialConnectionSchema::new)
    }
}

impl MaterialNodeSchema {
    /// The value of parameter `name` (`parameters/<name>/value`).
    pub fn parameter_value(&self, name: Token) -> Option<SampledHandle> {
        child_container(self.parameters(), name)?
            .get(tokens().value)?
            .into_sampled()
    }

    /// The connections of input `name`.
    pub fn input_connection(&self, name: Token) -> Option<VectorHandle> {
        self.input_connections()?
            .as_container()?
            .get(name)?
            .into_vector()
    }
}
