//! The xformOp evaluator against USD: every static prim of the reference scenes, its ops as
//! authored (`xform_ops` of the flat scene JSON), evaluated by `xform_ops::local_matrix`, must
//! give USD's own local matrix (`local`) bit for bit.

use hydra_scene_io::xform_ops::{M4, Op, OpKind, OpValue, local_matrix};
use serde_json::Value as Json;

fn number(value: &Json) -> f64 {
    match value {
        Json::Number(n) => n.as_f64().expect("number"),
        Json::String(s) if s == "nan" => f64::NAN,
        Json::String(s) if s == "inf" => f64::INFINITY,
        Json::String(s) if s == "-inf" => f64::NEG_INFINITY,
        other => panic!("not a number: {other}"),
    }
}

fn value(json: &Json) -> OpValue {
    match json {
        Json::Object(q) => {
            let imaginary: Vec<f64> = q["imaginary"]
                .as_array()
                .unwrap()
                .iter()
                .map(number)
                .collect();
            OpValue::Quat(
                number(&q["real"]),
                [imaginary[0], imaginary[1], imaginary[2]],
            )
        }
        Json::Array(list) if list.len() == 3 => {
            let v: Vec<f64> = list.iter().map(number).collect();
            OpValue::Vec3([v[0], v[1], v[2]])
        }
        Json::Array(list) if list.len() == 16 => {
            let v: Vec<f64> = list.iter().map(number).collect();
            OpValue::Matrix(v.try_into().unwrap())
        }
        other => OpValue::Scalar(number(other)),
    }
}

fn ops(prim: &Json) -> Option<Vec<Op>> {
    prim["xform_ops"]
        .as_array()?
        .iter()
        .map(|op| {
            let name = op["name"].as_str()?;
            Some(Op {
                attribute: name.trim_start_matches("!invert!").into(),
                kind: OpKind::parse(op["op_type"].as_str()?)?,
                inverse: op["inverse"].as_bool()?,
                value: value(op.get("value")?),
            })
        })
        .collect()
}

fn rows(json: &Json) -> M4 {
    let v: Vec<f64> = json.as_array().unwrap().iter().map(number).collect();
    let mut m = [[0.0; 4]; 4];
    for r in 0..4 {
        m[r].copy_from_slice(&v[r * 4..r * 4 + 4]);
    }
    m
}

fn same_bits(a: &M4, b: &M4) -> bool {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .all(|(x, y)| (x.is_nan() && y.is_nan()) || x.to_bits() == y.to_bits())
}

#[test]
fn static_ops_give_usds_local_matrices_bit_for_bit() {
    let mut checked = 0;
    let mut mismatches = Vec::new();
    for name in ["a_chain1000", "c_extreme", "e_shading_vis_purpose"] {
        let file = format!(
            "{}/../../tests/data/oracle/{name}.scene.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let scene: Json = serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        for prim in scene["prims"].as_array().unwrap() {
            let (Some(ops), Some(local)) = (ops(prim), prim.get("local")) else {
                continue;
            };
            let (ours, _) = local_matrix(&ops);
            let usd = rows(local);
            checked += 1;
            if !same_bits(&ours, &usd) {
                mismatches.push(format!(
                    "{name} {}: ours {ours:?}\n   usd {usd:?}",
                    prim["path"]
                ));
            }
        }
    }
    assert!(checked > 1000, "{checked}");
    assert!(
        mismatches.is_empty(),
        "{} of {checked} differ:\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}

#[test]
fn time_sampled_ops_give_usds_local_matrices_at_every_query() {
    use hydra_scene_io::xform_ops::{Precision, sample};
    let file = format!(
        "{}/../../tests/data/oracle/d_timesampled.scene.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let scene: Json = serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    let times: Vec<f64> = scene["queries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| number(&q["time"]))
        .collect();
    let mut checked = 0;
    let mut mismatches = Vec::new();
    for prim in scene["prims"].as_array().unwrap() {
        let (Some(authored), Some(local_at)) =
            (prim["xform_ops"].as_array(), prim["local_at"].as_array())
        else {
            continue;
        };
        for (k, &time) in times.iter().enumerate() {
            let ops: Vec<Op> = authored
                .iter()
                .map(|op| {
                    let precision = Precision::parse(op["precision"].as_str().unwrap()).unwrap();
                    let value = match op.get("samples") {
                        Some(samples) => {
                            let samples: Vec<(f64, OpValue)> = samples
                                .as_array()
                                .unwrap()
                                .iter()
                                .map(|s| (number(&s[0]), value(&s[1])))
                                .collect();
                            sample(&samples, precision, time).unwrap()
                        }
                        None => value(&op["value"]),
                    };
                    Op {
                        attribute: op["name"]
                            .as_str()
                            .unwrap()
                            .trim_start_matches("!invert!")
                            .into(),
                        kind: OpKind::parse(op["op_type"].as_str().unwrap()).unwrap(),
                        inverse: op["inverse"].as_bool().unwrap(),
                        value,
                    }
                })
                .collect();
            let (ours, _) = local_matrix(&ops);
            let usd = rows(&local_at[k]);
            checked += 1;
            if !same_bits(&ours, &usd) {
                mismatches.push(format!(
                    "{} t={time}: ours {ours:?}\n   usd {usd:?}",
                    prim["path"]
                ));
            }
        }
    }
    assert!(checked > 300, "{checked}");
    assert!(
        mismatches.is_empty(),
        "{} of {checked} differ:\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}
