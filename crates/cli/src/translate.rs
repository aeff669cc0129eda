//! `hydra-emu translate`: the other side of the dirty-bits ↔ locators translation for one prim
//! type, one item a line, with Hydra's names.

use std::io::Write;

use clap::Args as ClapArgs;
use hydra::core::legacy::DirtyBitsTranslator;
use hydra::core::locator::Locator;
use hydra::core::locator_set::LocatorSet;
use hydra::core::token::Token;

use crate::error::CliError;

/// The arguments of `translate`.
#[derive(Debug, ClapArgs)]
#[command(group = clap::ArgGroup::new("side").required(true).args(["bits", "locators"]))]
pub struct Args {
    /// The prim type (`mesh`, `camera`, `rectLight`, `renderSettings`, ...); its class is
    /// looked up.
    #[arg(long)]
    prim_type: String,
    /// Dirty bits by Hydra's names, comma-separated (`DirtyPoints,DirtyTransform`;
    /// `Custom(1<<27)` for a custom bit).
    #[arg(long, value_delimiter = ',')]
    bits: Option<Vec<String>>,
    /// Locators, comma-separated (`primvars/points,xform`).
    #[arg(long, value_delimiter = ',')]
    locators: Option<Vec<String>>,
}

/// Prints the translation of `args` to `out`: one locator a line for bits, one bit name a line
/// for locators (the universal set prints as `<everything>`).
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    let translator = DirtyBitsTranslator::new();
    let ty = Token::new(&args.prim_type);
    let class = translator
        .class_of(ty)
        .ok_or_else(|| CliError::UnknownPrimType {
            ty: args.prim_type.clone(),
        })?;
    let mut text = String::new();
    if let Some(names) = &args.bits {
        let mut bits = 0u32;
        for name in names.iter().map(|n| n.trim()).filter(|n| !n.is_empty()) {
            bits |=
                translator
                    .bit_from_name(class, ty, name)
                    .ok_or_else(|| CliError::UnknownBit {
                        name: name.to_owned(),
                        ty: args.prim_type.clone(),
                        class,
                        known: translator
                            .bit_names(class, ty, u32::MAX)
                            .into_iter()
                            .filter(|name| !name.starts_with("Custom("))
                            .collect::<Vec<_>>()
                            .join(", "),
                    })?;
        }
        let locators = translator.bits_to_locators(class, ty, bits);
        if locators.is_universal() {
            text.push_str("<everything>\n");
        } else {
            for locator in &locators {
                text.push_str(&format!("{locator}\n"));
            }
        }
    }
    if let Some(texts) = &args.locators {
        let mut set = LocatorSet::new();
        for text in texts.iter().map(|t| t.trim()).filter(|t| !t.is_empty()) {
            let locator = Locator::parse(text).map_err(|error| CliError::BadLocator {
                text: text.to_owned(),
                reason: error.to_string(),
            })?;
            set.insert(locator);
        }
        let bits = translator.locators_to_bits(class, ty, &set);
        for name in translator.bit_names(class, ty, bits) {
            text.push_str(&format!("{name}\n"));
        }
    }
    out.write_all(text.as_bytes())?;
    Ok(())
}
