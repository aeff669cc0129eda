//! The `light` schema.

use glam::Vec3;

use crate::data_source::DataSource;
use crate::token::Token;

crate::schema::schema! {
    /// `light`: the common UsdLux parameters. Other parameters are reachable through
    /// [`LightSchema::param`].
    LightSchema, LightSchemaBuilder, locator [light];
    /// Linear intensity.
    intensity: sampled<f32> = intensity,
    /// Exposure in stops.
    exposure: sampled<f32> = exposure,
    /// Linear color.
    color: sampled<Vec3> = color,
    /// Sphere or disk radius.
    radius: sampled<f32> = radius,
    /// Distant-light angular diameter in degrees.
    angle: sampled<f32> = angle,
    /// Rect-light width.
    width: sampled<f32> = width,
    /// Rect-light height.
    height: sampled<f32> = height,
    /// Whether power is normalized by area.
    normalize: sampled<bool> = normalize,
    /// Whether the light casts shadows.
    shadow_enable: sampled<bool> = shadow_enable,
}

impl LightSchema {
    /// Any light parameter by name (`shaping:cone:angle`, ...).
    pub fn param(&self, name: Token) -> Option<DataSource> {
        self.container.get(name)
    }
}
