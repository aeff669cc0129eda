//! Dirty bits: the old API's change vocabulary, with Hydra's names and bit positions.
//!
//! One `bitflags` type per prim class. Every type keeps bits it does not name (`const _ = !0`),
//! so bits a render delegate defines for itself (rprim custom bits `1 << 24` to `1 << 30`)
//! survive every operation. [`names`] gives Hydra's spelling of each bit (`DirtyPoints`) for
//! transcripts and the command line.

use bitflags::bitflags;

bitflags! {
    /// `HdChangeTracker` rprim bits. `ALL_DIRTY` is every bit but `VARYING`, as in Hydra.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct RprimDirtyBits: u32 {
        /// Initialize the representation.
        const INIT_REPR = 1 << 0;
        /// The prim changes often.
        const VARYING = 1 << 1;
        /// Picking id.
        const PRIM_ID = 1 << 2;
        /// Bounds.
        const EXTENT = 1 << 3;
        /// Display style (refine level, flat shading, ...).
        const DISPLAY_STYLE = 1 << 4;
        /// The `points` primvar.
        const POINTS = 1 << 5;
        /// Any primvar.
        const PRIMVAR = 1 << 6;
        /// The bound material.
        const MATERIAL_ID = 1 << 7;
        /// Mesh or curve topology.
        const TOPOLOGY = 1 << 8;
        /// The transform.
        const TRANSFORM = 1 << 9;
        /// Visibility.
        const VISIBILITY = 1 << 10;
        /// The `normals` primvar.
        const NORMALS = 1 << 11;
        /// Double-sidedness.
        const DOUBLE_SIDED = 1 << 12;
        /// Cull style.
        const CULL_STYLE = 1 << 13;
        /// Subdivision tags.
        const SUBDIV_TAGS = 1 << 14;
        /// The `widths` primvar.
        const WIDTHS = 1 << 15;
        /// The instancer binding.
        const INSTANCER = 1 << 16;
        /// Instance indices.
        const INSTANCE_INDEX = 1 << 17;
        /// The representation selector.
        const REPR = 1 << 18;
        /// The render tag (purpose).
        const RENDER_TAG = 1 << 19;
        /// Computation primvar descriptors.
        const COMPUTATION_PRIMVAR_DESC = 1 << 20;
        /// Light-linking categories.
        const CATEGORIES = 1 << 21;
        /// Volume field bindings.
        const VOLUME_FIELD = 1 << 22;
        /// A new representation was requested.
        const NEW_REPR = 1 << 23;
        /// Everything but `VARYING`.
        const ALL_DIRTY = !(1 << 1);
        /// The bits a render delegate may use for itself.
        const CUSTOM_BITS = 0x7f00_0000;
        const _ = !0;
    }
}

bitflags! {
    /// `HdCamera` bits.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct CameraDirtyBits: u32 {
        /// The transform.
        const TRANSFORM = 1 << 0;
        /// Projection and lens parameters.
        const PARAMS = 1 << 1;
        /// Clip planes.
        const CLIP_PLANES = 1 << 2;
        /// Window policy.
        const WINDOW_POLICY = 1 << 3;
        /// All of the above.
        const ALL_DIRTY = 0xf;
        const _ = !0;
    }
}

bitflags! {
    /// `HdLight` bits (also light filters and mesh lights).
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct LightDirtyBits: u32 {
        /// The transform.
        const TRANSFORM = 1 << 0;
        /// Light parameters.
        const PARAMS = 1 << 1;
        /// Shadow parameters.
        const SHADOW_PARAMS = 1 << 2;
        /// Light-linking collections.
        const COLLECTION = 1 << 3;
        /// The light's material network.
        const RESOURCE = 1 << 4;
        /// The instancer binding.
        const INSTANCER = 1 << 16;
        /// All of the above.
        const ALL_DIRTY = 0x1f | (1 << 16);
        const _ = !0;
    }
}

bitflags! {
    /// `HdMaterial` bits.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct MaterialDirtyBits: u32 {
        /// Parameters.
        const PARAMS = 1 << 2;
        /// The network.
        const RESOURCE = 1 << 3;
        /// Both.
        const ALL_DIRTY = (1 << 2) | (1 << 3);
        const _ = !0;
    }
}

bitflags! {
    /// `HdCoordSys` bits.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct CoordSysDirtyBits: u32 {
        /// The coordinate system's name.
        const NAME = 1 << 0;
        /// The transform.
        const TRANSFORM = 1 << 1;
        /// Both.
        const ALL_DIRTY = 0x3;
        const _ = !0;
    }
}

bitflags! {
    /// Instancer bits (they reuse `HdChangeTracker`'s positions).
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct InstancerDirtyBits: u32 {
        /// Instancer primvars (positions, orientations, ...).
        const PRIMVAR = 1 << 6;
        /// The transform.
        const TRANSFORM = 1 << 9;
        /// Visibility.
        const VISIBILITY = 1 << 10;
        /// The instancer's own instancer binding.
        const INSTANCER = 1 << 16;
        /// Instance indices.
        const INSTANCE_INDEX = 1 << 17;
        /// Instance categories.
        const CATEGORIES = 1 << 21;
        /// Everything but `VARYING`, as for rprims.
        const ALL_DIRTY = !(1 << 1);
        const _ = !0;
    }
}

bitflags! {
    /// `HdRenderBuffer` bits.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct RenderBufferDirtyBits: u32 {
        /// Dimensions, format, multisampling.
        const DESCRIPTION = 1 << 0;
        /// All of the above.
        const ALL_DIRTY = 1 << 0;
        const _ = !0;
    }
}

bitflags! {
    /// `HdRenderSettings` bits.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
    pub struct RenderSettingsDirtyBits: u32 {
        /// Whether the settings prim is active.
        const ACTIVE = 1 << 1;
        /// Namespaced settings.
        const NAMESPACED_SETTINGS = 1 << 2;
        /// Render products.
        const RENDER_PRODUCTS = 1 << 3;
        /// Included purposes.
        const INCLUDED_PURPOSES = 1 << 4;
        /// Material binding purposes.
        const MATERIAL_BINDING_PURPOSES = 1 << 5;
        /// Rendering color space.
        const RENDERING_COLOR_SPACE = 1 << 6;
        /// Shutter interval.
        const SHUTTER_INTERVAL = 1 << 7;
        /// Frame number.
        const FRAME_NUMBER = 1 << 8;
        /// All of the above.
        const ALL_DIRTY = 0x1fe;
        const _ = !0;
    }
}

/// The bits an sprim is synced with: those of its type's class, read through the typed view
/// of that class ([`camera`](Self::camera), [`light`](Self::light), ...). Bits the view does
/// not name are kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct SprimDirtyBits(u32);

impl SprimDirtyBits {
    /// The bits as they are.
    pub const fn from_bits_retain(bits: u32) -> SprimDirtyBits {
        SprimDirtyBits(bits)
    }
    /// The raw bits.
    pub const fn bits(self) -> u32 {
        self.0
    }
    /// As camera bits.
    pub const fn camera(self) -> CameraDirtyBits {
        CameraDirtyBits::from_bits_retain(self.0)
    }
    /// As light bits (every light type, light filters included).
    pub const fn light(self) -> LightDirtyBits {
        LightDirtyBits::from_bits_retain(self.0)
    }
    /// As material bits.
    pub const fn material(self) -> MaterialDirtyBits {
        MaterialDirtyBits::from_bits_retain(self.0)
    }
    /// As coordinate-system bits.
    pub const fn coord_sys(self) -> CoordSysDirtyBits {
        CoordSysDirtyBits::from_bits_retain(self.0)
    }
    /// As instancer bits.
    pub const fn instancer(self) -> InstancerDirtyBits {
        InstancerDirtyBits::from_bits_retain(self.0)
    }
}

/// The bits a bprim is synced with, read through the typed view of its class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct BprimDirtyBits(u32);

impl BprimDirtyBits {
    /// The bits as they are.
    pub const fn from_bits_retain(bits: u32) -> BprimDirtyBits {
        BprimDirtyBits(bits)
    }
    /// The raw bits.
    pub const fn bits(self) -> u32 {
        self.0
    }
    /// As render buffer bits.
    pub const fn render_buffer(self) -> RenderBufferDirtyBits {
        RenderBufferDirtyBits::from_bits_retain(self.0)
    }
    /// As render settings bits.
    pub const fn render_settings(self) -> RenderSettingsDirtyBits {
        RenderSettingsDirtyBits::from_bits_retain(self.0)
    }
}

/// Hydra's names of the rprim bits, lowest bit first (`DirtyPoints`, ...).
pub const RPRIM_BIT_NAMES: [(RprimDirtyBits, &str); 24] = [
    (RprimDirtyBits::INIT_REPR, "InitRepr"),
    (RprimDirtyBits::VARYING, "Varying"),
    (RprimDirtyBits::PRIM_ID, "DirtyPrimID"),
    (RprimDirtyBits::EXTENT, "DirtyExtent"),
    (RprimDirtyBits::DISPLAY_STYLE, "DirtyDisplayStyle"),
    (RprimDirtyBits::POINTS, "DirtyPoints"),
    (RprimDirtyBits::PRIMVAR, "DirtyPrimvar"),
    (RprimDirtyBits::MATERIAL_ID, "DirtyMaterialId"),
    (RprimDirtyBits::TOPOLOGY, "DirtyTopology"),
    (RprimDirtyBits::TRANSFORM, "DirtyTransform"),
    (RprimDirtyBits::VISIBILITY, "DirtyVisibility"),
    (RprimDirtyBits::NORMALS, "DirtyNormals"),
    (RprimDirtyBits::DOUBLE_SIDED, "DirtyDoubleSided"),
    (RprimDirtyBits::CULL_STYLE, "DirtyCullStyle"),
    (RprimDirtyBits::SUBDIV_TAGS, "DirtySubdivTags"),
    (RprimDirtyBits::WIDTHS, "DirtyWidths"),
    (RprimDirtyBits::INSTANCER, "DirtyInstancer"),
    (RprimDirtyBits::INSTANCE_INDEX, "DirtyInstanceIndex"),
    (RprimDirtyBits::REPR, "DirtyRepr"),
    (RprimDirtyBits::RENDER_TAG, "DirtyRenderTag"),
    (
        RprimDirtyBits::COMPUTATION_PRIMVAR_DESC,
        "DirtyComputationPrimvarDesc",
    ),
    (RprimDirtyBits::CATEGORIES, "DirtyCategories"),
    (RprimDirtyBits::VOLUME_FIELD, "DirtyVolumeField"),
    (RprimDirtyBits::NEW_REPR, "NewRepr"),
];

/// Hydra's names of the set rprim bits, lowest first; unnamed (custom) bits as `Custom(1<<n)`.
pub fn names(bits: RprimDirtyBits) -> Vec<String> {
    let mut out: Vec<String> = RPRIM_BIT_NAMES
        .iter()
        .filter(|(bit, _)| bits.contains(*bit))
        .map(|(_, name)| (*name).to_owned())
        .collect();
    for n in 24..32 {
        if bits.bits() & (1 << n) != 0 {
            out.push(format!("Custom(1<<{n})"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_match_hydra() {
        assert_eq!(RprimDirtyBits::TRANSFORM.bits(), 1 << 9);
        assert_eq!(RprimDirtyBits::ALL_DIRTY.bits(), !2);
        assert_eq!(RprimDirtyBits::VOLUME_FIELD.bits(), 1 << 22);
        assert_eq!(LightDirtyBits::INSTANCER.bits(), 1 << 16);
        assert_eq!(MaterialDirtyBits::RESOURCE.bits(), 1 << 3);
        assert_eq!(RenderSettingsDirtyBits::FRAME_NUMBER.bits(), 1 << 8);
    }

    #[test]
    fn custom_bits_survive() {
        let custom = RprimDirtyBits::from_bits_retain(1 << 27);
        let bits = custom | RprimDirtyBits::POINTS;
        assert_eq!(bits.bits(), (1 << 27) | (1 << 5));
        assert!(RprimDirtyBits::CUSTOM_BITS.contains(custom));
        assert_eq!(names(bits), ["DirtyPoints", "Custom(1<<27)"]);
    }
}
