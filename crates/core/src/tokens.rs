//! Well-known tokens: every name the schemas, filters and shims use, interned once.
//!
//! Access them through [`tokens()`]: `tokens().xform`. The table is built on first use and never
//! changes; reading a field is a plain load, so this is fine on hot paths (unlike
//! [`Token::new`], which takes the interner's lock).

use crate::sync::LazyLock;
use crate::token::Token;

macro_rules! well_known_tokens {
    ($($field:ident => $text:literal),* $(,)?) => {
        /// The table of well-known tokens; see the module docs.
        #[derive(Debug)]
        pub struct Tokens {
            $(
                #[doc = concat!("`\"", $text, "\"`")]
                pub $field: Token,
            )*
        }

        impl Tokens {
            fn intern() -> Tokens {
                Tokens { $($field: Token::new($text),)* }
            }
        }
    };
}

well_known_tokens! {
    empty => "",

    // Prim-level data source names (schema tokens).
    xform => "xform",
    mesh => "mesh",
    basis_curves => "basisCurves",
    primvars => "primvars",
    material_bindings => "materialBindings",
    material => "material",
    visibility => "visibility",
    purpose => "purpose",
    extent => "extent",
    camera => "camera",
    light => "light",
    instanced_by => "instancedBy",
    instancer_topology => "instancerTopology",
    dependencies => "__dependencies",
    display_style => "displayStyle",
    categories => "categories",
    ext_computation_primvars => "extComputationPrimvars",
    coord_sys_binding => "coordSysBinding",
    volume_field_binding => "volumeFieldBinding",

    // xform
    matrix => "matrix",
    reset_xform_stack => "resetXformStack",

    // mesh and basisCurves
    topology => "topology",
    subdivision_scheme => "subdivisionScheme",
    subdivision_tags => "subdivisionTags",
    double_sided => "doubleSided",
    face_vertex_counts => "faceVertexCounts",
    face_vertex_indices => "faceVertexIndices",
    hole_indices => "holeIndices",
    orientation => "orientation",
    right_handed => "rightHanded",
    left_handed => "leftHanded",
    catmull_clark => "catmullClark",
    loop_ => "loop",
    bilinear => "bilinear",
    none => "none",
    curve_vertex_counts => "curveVertexCounts",
    curve_indices => "curveIndices",
    basis => "basis",
    type_ => "type",
    wrap => "wrap",
    bezier => "bezier",
    bspline => "bspline",
    catmull_rom => "catmullRom",
    linear => "linear",
    cubic => "cubic",
    nonperiodic => "nonperiodic",
    periodic => "periodic",
    pinned => "pinned",

    // primvars
    primvar_value => "primvarValue",
    indexed_primvar_value => "indexedPrimvarValue",
    indices => "indices",
    interpolation => "interpolation",
    role => "role",
    constant => "constant",
    uniform => "uniform",
    varying => "varying",
    vertex => "vertex",
    face_varying => "faceVarying",
    instance => "instance",
    point => "point",
    normal => "normal",
    vector => "vector",
    color => "color",
    texture_coordinate => "textureCoordinate",
    points => "points",
    normals => "normals",
    widths => "widths",
    display_color => "displayColor",
    display_opacity => "displayOpacity",

    // material bindings and materials
    path => "path",
    binding_strength => "bindingStrength",
    stronger_than_descendants => "strongerThanDescendants",
    weaker_than_descendants => "weakerThanDescendants",
    preview => "preview",
    full => "full",
    nodes => "nodes",
    terminals => "terminals",
    node_identifier => "nodeIdentifier",
    parameters => "parameters",
    input_connections => "inputConnections",
    upstream_node_path => "upstreamNodePath",
    upstream_node_output_name => "upstreamNodeOutputName",
    value => "value",
    surface => "surface",
    displacement => "displacement",
    volume => "volume",
    diffuse_color => "diffuseColor",

    // purpose values
    geometry => "geometry",
    render => "render",
    proxy => "proxy",
    guide => "guide",

    // extent
    min => "min",
    max => "max",

    // camera
    projection => "projection",
    perspective => "perspective",
    orthographic => "orthographic",
    horizontal_aperture => "horizontalAperture",
    vertical_aperture => "verticalAperture",
    horizontal_aperture_offset => "horizontalApertureOffset",
    vertical_aperture_offset => "verticalApertureOffset",
    focal_length => "focalLength",
    clipping_range => "clippingRange",
    clipping_planes => "clippingPlanes",
    f_stop => "fStop",
    focus_distance => "focusDistance",
    shutter_open => "shutterOpen",
    shutter_close => "shutterClose",
    exposure => "exposure",

    // light
    intensity => "intensity",
    radius => "radius",
    angle => "angle",
    width => "width",
    height => "height",
    normalize => "normalize",
    shadow_enable => "shadowEnable",
    color_temperature => "colorTemperature",
    enable_color_temperature => "enableColorTemperature",
    texture_file => "textureFile",

    // instancing
    paths => "paths",
    prototype_roots => "prototypeRoots",
    prototypes => "prototypes",
    instance_indices => "instanceIndices",
    mask => "mask",
    instance_locations => "instanceLocations",

    // implicit surfaces
    cube => "cube",
    sphere => "sphere",
    cylinder => "cylinder",
    cone => "cone",
    capsule => "capsule",
    size => "size",
    axis => "axis",
    x => "X",
    y => "Y",
    z => "Z",

    // legacy prim types and dirty-bit locators
    instancer => "instancer",
    render_buffer => "renderBuffer",
    render_settings => "renderSettings",
    coord_sys => "coordSys",
    light_filter => "lightFilter",
    distant_light => "distantLight",
    sphere_light => "sphereLight",
    rect_light => "rectLight",
    disk_light => "diskLight",
    cylinder_light => "cylinderLight",
    dome_light => "domeLight",
    simple_light => "simpleLight",
    portal_light => "portalLight",
    mesh_light => "meshLight",
    cull_style => "cullStyle",
    repr_selector => "reprSelector",
    instance_categories => "instanceCategories",
    collections => "collections",
    name => "name",
    active => "active",
    frame => "frame",
    namespaced_settings => "namespacedSettings",
    render_products => "renderProducts",
    included_purposes => "includedPurposes",
    material_binding_purposes => "materialBindingPurposes",
    rendering_color_space => "renderingColorSpace",
    shutter_interval => "shutterInterval",

    // __dependencies
    depended_on_prim_path => "dependedOnPrimPath",
    depended_on_data_source_locator => "dependedOnDataSourceLocator",
    affected_data_source_locator => "affectedDataSourceLocator",
}

static TOKENS: LazyLock<Tokens> = LazyLock::new(Tokens::intern);

/// The process-wide table of well-known tokens.
#[inline]
pub fn tokens() -> &'static Tokens {
    &TOKENS
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_holds_the_usd_spellings() {
        let t = tokens();
        assert_eq!(t.basis_curves.as_str(), "basisCurves");
        assert_eq!(t.dependencies.as_str(), "__dependencies");
        assert_eq!(t.type_.as_str(), "type");
        assert!(t.empty.is_empty());
        assert_eq!(t.xform, Token::new("xform"));
    }
}
