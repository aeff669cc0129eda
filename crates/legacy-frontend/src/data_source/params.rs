//! Camera and light parameters: one `camera_param` / `light_param` call per field on each read.

use hydra_core::data_source::{ContainerDataSource, DataSource, Names};
use hydra_core::legacy::SceneDelegate;
use hydra_core::path::Path;
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;

use super::prim::PrimHandle;
use super::sampled::DelegateValue;

type ParamGetter = fn(&dyn SceneDelegate, &Path, Token) -> Value;

/// Named parameters served by one delegate call each, on read. Lists only the parameters the
/// delegate has a value for, so `names` and `get` agree.
struct Params {
    prim: PrimHandle,
    fields: Vec<Token>,
    getter: ParamGetter,
}

impl ContainerDataSource for Params {
    fn names(&self) -> Names {
        let prim = &self.prim;
        self.fields
            .iter()
            .copied()
            .filter(|&f| !(self.getter)(prim.delegate.as_ref(), &prim.id, f).is_empty())
            .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let prim = &self.prim;
        if !self.fields.contains(&name)
            || (self.getter)(prim.delegate.as_ref(), &prim.id, name).is_empty()
        {
            return None;
        }
        let (prim, getter) = (prim.clone(), self.getter);
        Some(DelegateValue::uniform(None, move || {
            getter(prim.delegate.as_ref(), &prim.id, name)
        }))
    }
}

pub(super) fn params(prim: PrimHandle, fields: Vec<Token>, getter: ParamGetter) -> DataSource {
    DataSource::Container(Arc::new(Params {
        prim,
        fields,
        getter,
    }))
}

/// The camera parameters a legacy camera serves (`camera_param` names); others do not reach a
/// scene index.
pub fn camera_param_names() -> Vec<Token> {
    let t = tokens();
    vec![
        t.projection,
        t.horizontal_aperture,
        t.vertical_aperture,
        t.horizontal_aperture_offset,
        t.vertical_aperture_offset,
        t.focal_length,
        t.clipping_range,
        t.f_stop,
        t.focus_distance,
        t.shutter_open,
        t.shutter_close,
        t.exposure,
    ]
}

/// The light parameters a legacy light serves (`light_param` names); others do not reach a
/// scene index.
pub fn light_param_names() -> Vec<Token> {
    let t = tokens();
    vec![
        t.intensity,
        t.exposure,
        t.color,
        t.radius,
        t.angle,
        t.width,
        t.height,
        t.normalize,
        t.shadow_enable,
        t.texture_file,
        t.enable_color_temperature,
        t.color_temperature,
    ]
}
