//! The `material` schema: render context → material network.
//!
//! A network holds `nodes` (node name → identifier, parameters, input connections) and
//! `terminals` (terminal name such as `surface` → connection to a node output). The universal
//! render context is the empty token.

use crate::data_source::{ContainerHandle, SampledHandle, VectorHandle};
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
