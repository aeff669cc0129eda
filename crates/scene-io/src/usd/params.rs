//! Camera and light parameters under their Hydra names, as UsdImaging serves them: the
//! authored value, else the schema's fallback (USD 26.11's `UsdGeomCamera` and `UsdLux`
//! schemas; `tests/data/scenes` checks them against USD). A light's `inputs:` attributes not
//! in the table keep their name without the namespace (`shaping:cone:angle`).

use glam::{Vec2, Vec3};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;

use super::source::PrimRef;
use super::values::{as_declared, convert};

/// `(USD attribute, Hydra name, fallback)` of every camera parameter.
fn camera_table() -> Vec<(&'static str, Token, Value)> {
    let t = tokens();
    vec![
        ("projection", t.projection, Value::Token(t.perspective)),
        ("focalLength", t.focal_length, Value::Float(50.0)),
        (
            "horizontalAperture",
            t.horizontal_aperture,
            Value::Float(20.955),
        ),
        (
            "verticalAperture",
            t.vertical_aperture,
            Value::Float(15.2908),
        ),
        (
            "horizontalApertureOffset",
            t.horizontal_aperture_offset,
            Value::Float(0.0),
        ),
        (
            "verticalApertureOffset",
            t.vertical_aperture_offset,
            Value::Float(0.0),
        ),
        (
            "clippingRange",
            t.clipping_range,
            Value::Vec2f(Vec2::new(1.0, 1_000_000.0)),
        ),
        ("fStop", t.f_stop, Value::Float(0.0)),
        ("focusDistance", t.focus_distance, Value::Float(0.0)),
        ("shutter:open", t.shutter_open, Value::Double(0.0)),
        ("shutter:close", t.shutter_close, Value::Double(0.0)),
        ("exposure", t.exposure, Value::Float(0.0)),
    ]
}

/// `(USD attribute, Hydra name, fallback)` of the parameters of light type `file_type`.
fn light_table(file_type: &str) -> Vec<(&'static str, Token, Value)> {
    let t = tokens();
    let intensity = if file_type == "DistantLight" {
        50.0
    } else {
        1.0
    };
    let mut table = vec![
        ("inputs:intensity", t.intensity, Value::Float(intensity)),
        ("inputs:exposure", t.exposure, Value::Float(0.0)),
        ("inputs:color", t.color, Value::Vec3f(Vec3::ONE)),
        ("inputs:normalize", t.normalize, Value::Bool(false)),
        (
            "inputs:enableColorTemperature",
            t.enable_color_temperature,
            Value::Bool(false),
        ),
        (
            "inputs:colorTemperature",
            t.color_temperature,
            Value::Float(6500.0),
        ),
    ];
    match file_type {
        "SphereLight" | "DiskLight" => {
            table.push(("inputs:radius", t.radius, Value::Float(0.5)));
        }
        "CylinderLight" => {
            table.push(("inputs:radius", t.radius, Value::Float(0.5)));
            table.push(("inputs:length", Token::new("length"), Value::Float(1.0)));
        }
        "RectLight" => {
            table.push(("inputs:width", t.width, Value::Float(1.0)));
            table.push(("inputs:height", t.height, Value::Float(1.0)));
            table.push((
                "inputs:texture:file",
                t.texture_file,
                Value::String("".into()),
            ));
        }
        "DistantLight" => table.push(("inputs:angle", t.angle, Value::Float(0.53))),
        "DomeLight" => {
            table.push((
                "inputs:texture:file",
                t.texture_file,
                Value::String("".into()),
            ));
        }
        _ => {}
    }
    table
}

/// True for the UsdLux light types the store reads parameters of.
pub(super) fn is_light(file_type: &str) -> bool {
    matches!(
        file_type,
        "DistantLight" | "SphereLight" | "RectLight" | "DiskLight" | "CylinderLight" | "DomeLight"
    )
}

/// The parameters of a camera or light prim; nothing for other types.
pub(super) fn params_of(
    prim: &PrimRef,
    file_type: &str,
    warn: &mut impl FnMut(String),
) -> Vec<(Token, Value)> {
    let (table, extra_inputs) = if file_type == "Camera" {
        (camera_table(), false)
    } else if is_light(file_type) {
        (light_table(file_type), true)
    } else {
        return Vec::new();
    };
    let mut params = Vec::with_capacity(table.len());
    for (attribute, name, fallback) in &table {
        let authored = prim.default(attribute);
        let value = match authored.as_ref().map(convert) {
            Some(Some(value)) => as_declared(value, fallback),
            Some(None) => {
                warn(format!(
                    "{attribute} has a value of a kind not modelled: the fallback is used"
                ));
                fallback.clone()
            }
            None => fallback.clone(),
        };
        params.push((*name, value));
    }
    if extra_inputs {
        for property in prim.properties() {
            let Some(input) = property.strip_prefix("inputs:") else {
                continue;
            };
            if table.iter().any(|(known, _, _)| *known == property) {
                continue;
            }
            if let Some(value) = prim.default(property).as_ref().and_then(convert) {
                params.push((Token::new(input), value));
            }
        }
    }
    params
}
