//! The built-in subjects PFL, KWR and IBL made by the engine's anthropometric scaling of HSR
//! (2.6.5, `builtin::scaled_lower_limb`) against the subjects' model files written by
//! models/generate_*.py (which scale the gait2392 geometry along the long axes in Python):
//! the same joint centres, muscle points (to the files' rounding) and PCSA scale.

use myoforce_io::builtin;

#[test]
fn scaled_subjects_match_their_generated_files() {
    for subject in ["PFL", "KWR", "IBL", "HSR"] {
        let scaled = builtin::scaled_lower_limb(subject).unwrap();
        let file = builtin::lower_limb(subject).unwrap();
        assert_eq!(scaled.muscles.len(), file.muscles.len());
        let mut worst = 0.0f64;
        for (a, b) in scaled.muscles.iter().zip(&file.muscles) {
            assert_eq!(a.name, b.name);
            for (sa, sb) in a.strands.iter().zip(&b.strands) {
                assert_eq!(sa.len(), sb.len(), "{subject} {}", a.name);
                for (pa, pb) in sa.iter().zip(sb) {
                    assert_eq!(pa.body, pb.body);
                    for k in 0..3 {
                        worst = worst.max((pa.location[k] - pb.location[k]).abs());
                    }
                }
            }
        }
        // the files hold 5 decimals (10 um); scaling HSR's rounded points adds at most that
        assert!(
            worst < 2.5e-5,
            "{subject}: muscle points differ by up to {worst} m"
        );
        for (ja, jb) in scaled.joints.iter().zip(&file.joints) {
            let d =
                (ja.frame_in_parent.location_in_body - jb.frame_in_parent.location_in_body).norm();
            assert!(
                d < 1e-9,
                "{subject} joint {}: centre differs by {d} m",
                ja.name
            );
        }
        let ratio = scaled.pcsa_scale / file.pcsa_scale;
        assert!((ratio - 1.0).abs() < 1e-5, "{subject}: pcsa_scale {ratio}");
        for (ba, bb) in scaled.bodies.iter().zip(&file.bodies) {
            if ba.name != "pelvis" {
                assert_eq!(ba.mass, bb.mass, "{subject} {}", ba.name);
            }
        }
        scaled.build().unwrap();
    }
}
