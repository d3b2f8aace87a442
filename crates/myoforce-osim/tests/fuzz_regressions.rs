//! Inputs the fuzz targets (`fuzz/`) found or that guard what they check, minimized and written
//! inline: each must give an error naming the file and the place, never a panic, a stack
//! overflow or a hang.

use myoforce_osim::actuators::parse_actuators;
use myoforce_osim::loads::parse_external_loads;
use myoforce_osim::parse_model;
use std::path::Path;

mod common;

fn has_all(text: &str, parts: &[&str]) {
    for p in parts {
        assert!(text.contains(p), "'{p}' missing from: {text}");
    }
}

/// An empty file: roxmltree's "no root node" has no position; the message now says where.
#[test]
fn an_empty_file_names_the_file_and_says_it_holds_no_element() {
    for text in ["", "\n\n", "<?xml version=\"1.0\"?>\n"] {
        let e = parse_model(text, Path::new("empty.osim"))
            .unwrap_err()
            .to_string();
        has_all(&e, &["empty.osim", "line", "holds no XML element"]);
        let e = parse_actuators(text, Path::new("empty.xml"))
            .unwrap_err()
            .to_string();
        has_all(&e, &["empty.xml", "line", "holds no XML element"]);
        let e = parse_external_loads(text, Path::new("loads.xml"))
            .unwrap_err()
            .to_string();
        has_all(&e, &["loads.xml", "line", "holds no XML element"]);
    }
}

#[test]
fn a_file_cut_short_says_it_ends_inside_an_element() {
    let e = parse_model(
        "<OpenSimDocument Version=\"40000\">\n<Model name=\"m\">\n",
        Path::new("cut.osim"),
    )
    .unwrap_err()
    .to_string();
    has_all(&e, &["cut.osim", "line 2", "ends"]);
}

fn nested_multipliers(depth: usize) -> (String, String) {
    let mut f = String::new();
    for _ in 0..depth {
        f.push_str("<MultiplierFunction><scale>1</scale><function>");
    }
    f.push_str("<Constant><value>1</value></Constant>");
    for _ in 0..depth {
        f.push_str("</function></MultiplierFunction>");
    }
    let text = format!(
        "<OpenSimDocument Version=\"40000\"><Model name=\"m\">\n<ConstraintSet><objects>\n\
         <CoordinateCouplerConstraint name=\"c\"><coupled_coordinates_function>{f}\
         </coupled_coordinates_function></CoordinateCouplerConstraint>\n\
         </objects></ConstraintSet></Model></OpenSimDocument>"
    );
    (text, f)
}

/// roxmltree's tokenizer recurses once per nesting level: 100 000 nested elements overflowed
/// the stack (in every XML reader). The nesting depth is now checked before parsing.
#[test]
fn deeply_nested_elements_are_an_error_not_a_stack_overflow() {
    let (text, _) = nested_multipliers(100_000);
    let e = parse_model(&text, Path::new("deep.osim"))
        .unwrap_err()
        .to_string();
    has_all(&e, &["deep.osim", "nested more than 256 deep at line 3"]);
    let text = format!("<ForceSet>\n{}", "<objects>".repeat(100_000));
    let e = parse_actuators(&text, Path::new("deep.xml"))
        .unwrap_err()
        .to_string();
    has_all(&e, &["deep.xml", "at line 2"]);
    let e = parse_external_loads(&text, Path::new("deep_loads.xml"))
        .unwrap_err()
        .to_string();
    has_all(&e, &["deep_loads.xml", "at line 2"]);
}

/// The reader recursed once per MultiplierFunction; nesting is now bounded below the XML
/// limit, with an error naming the element.
#[test]
fn nested_multiplier_functions_are_bounded() {
    let (text, _) = nested_multipliers(40);
    let e = parse_model(&text, Path::new("deep.osim"))
        .unwrap_err()
        .to_string();
    has_all(
        &e,
        &[
            "deep.osim",
            "line 3",
            "<MultiplierFunction>",
            "nested in more than 16",
        ],
    );
    // one level, as OpenSim writes them, still reads
    let (text, _) = nested_multipliers(1);
    parse_model(&text, Path::new("one.osim")).unwrap();
    // and so do comments, CDATA and quoted '>' that the depth scan skips
    let text = format!(
        "<!-- <a><b><c> -->\n{}",
        text.replace(
            "<Model name=\"m\">",
            "<Model name=\"m>\"><![CDATA[<x><y>]]><?pi <z>?>"
        )
    );
    parse_model(&text, Path::new("one.osim")).unwrap();
}

/// Found by the `osim` target (a Millard muscle's ForceVelocityCurve with isometric_slope
/// 0): the muscle's refusal named the element as `Millard2012EquilibriumMuscle 'name'`, not
/// as the element (`<Tag name="...">`) every other element error names.
#[test]
fn a_refused_muscle_physiology_names_the_element() {
    let Some(file) = common::data("osm-Gait10dof18musc/gait10dof18musc.osim") else {
        return;
    };
    let text = std::fs::read_to_string(&file).unwrap();
    let text = text.replacen(
        "<isometric_slope>5</isometric_slope>",
        "<isometric_slope>0</isometric_slope>",
        1,
    );
    let tree = parse_model(&text, Path::new("slope.osim")).unwrap();
    let Err(e) = myoforce_osim::convert(&tree, &myoforce_osim::ConversionOptions::default()) else {
        panic!("a muscle OpenSim refuses was converted");
    };
    match &e {
        myoforce_osim::OsimError::Element { element, line, .. } => {
            assert!(
                element.starts_with("<Millard2012EquilibriumMuscle name=\""),
                "{e}"
            );
            assert!(*line > 1, "{e}");
        }
        _ => panic!("not an element error: {e}"),
    }
    has_all(
        &e.to_string(),
        &["slope.osim", "isometric_slope 0 must exceed 1"],
    );
}
