//! The exact shortcuts (onset bound on K_I, reuse of the last evaluation's stress) change no
//! result: stress and state agree bit for bit with the shortcuts on and off.

use tonge_ramesh::tensor::{mul, rotation};
use tonge_ramesh::{Material, Params};

fn pair(name: &str, model: f64) -> (Material, Material) {
    let mut p = Params::preset(name).unwrap();
    p.set("damage_model", model).unwrap();
    let a = Material::new(p).unwrap();
    (a.clone().with_shortcuts(true), a.with_shortcuts(false))
}

#[test]
fn shortcuts_change_nothing() {
    for name in ["basalt", "pyrex"] {
        for model in [1.0, 2.0] {
            let (on, off) = pair(name, model);
            let q = rotation([1.0, 0.2, -0.4], 0.9);
            // A path through elastic loading, damage growth, unloading to tension and failure.
            let mut s_on = vec![0.0; on.state_len()];
            on.init_state(&mut s_on).unwrap();
            let mut s_off = s_on.clone();
            let mut f0 = tonge_ramesh::tensor::IDENTITY;
            let mut grew = false;
            for step in 1..=1500 {
                let t = step as f64;
                let e = -1.2e-5 * t + 4e-3 * (t / 150.0).sin().powi(2);
                let lat = (0.3 * e.abs()).exp();
                let f1 = mul(
                    &q,
                    &[
                        (e).exp(),
                        1e-4 * (t / 40.0).sin(),
                        0.0,
                        0.0,
                        lat,
                        0.0,
                        0.0,
                        0.0,
                        lat,
                    ],
                );
                let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
                let ra = on.update(1e-8, &f0, &f1, &mut a, &mut s_on);
                let rb = off.update(1e-8, &f0, &f1, &mut b, &mut s_off);
                assert_eq!(ra.is_ok(), rb.is_ok());
                assert_eq!(a, b, "{name} model {model} step {step}");
                assert_eq!(s_on, s_off, "{name} model {model} step {step}");
                if let (Ok(x), Ok(y)) = (ra, rb) {
                    assert_eq!(x.substeps, y.substeps);
                    assert_eq!(x.dissipated_energy, y.dissipated_energy);
                }
                grew |= s_on[on.layout().damage.unwrap()] > 0.0;
                f0 = f1;
            }
            assert!(grew, "{name}: the path must grow damage");
        }
    }
}
