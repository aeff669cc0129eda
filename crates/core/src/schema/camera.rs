//! The `camera` schema.

use glam::Vec2;

use crate::token::Token;

crate::schema::schema! {
    /// `camera`: projection and lens parameters, in USD's units (apertures and focal length in
    /// tenths of a scene unit).
    CameraSchema, CameraSchemaBuilder, locator [camera];
    /// `perspective` or `orthographic`.
    projection: sampled<Token> = projection,
    /// Horizontal film aperture.
    horizontal_aperture: sampled<f32> = horizontal_aperture,
    /// Vertical film aperture.
    vertical_aperture: sampled<f32> = vertical_aperture,
    /// Horizontal aperture offset.
    horizontal_aperture_offset: sampled<f32> = horizontal_aperture_offset,
    /// Vertical aperture offset.
    vertical_aperture_offset: sampled<f32> = vertical_aperture_offset,
    /// Focal length.
    focal_length: sampled<f32> = focal_length,
    /// Near and far clipping distances.
    clipping_range: sampled<Vec2> = clipping_range,
    /// Lens f-stop (0 disables depth of field).
    f_stop: sampled<f32> = f_stop,
    /// Distance to the focus plane.
    focus_distance: sampled<f32> = focus_distance,
    /// Shutter open, relative to the frame.
    shutter_open: sampled<f64> = shutter_open,
    /// Shutter close, relative to the frame.
    shutter_close: sampled<f64> = shutter_close,
    /// Exposure adjustment in stops.
    exposure: sampled<f32> = exposure,
}
