use tonge_ramesh::driver::*;
use tonge_ramesh::*;
fn main() {
    for name in ["basalt", "pyrex"] {
        for rate in [1e-3, 1.0, 1e2, 1e3, 1e4, 1e5] {
            let m = Material::preset(name).unwrap();
            let t = std::time::Instant::now();
            let r = run_point(
                &m,
                &Path::UniaxialStress,
                &DriverOptions {
                    rate,
                    ..Default::default()
                },
            );
            match r {
                Ok(r) => println!("{name} rate {rate:e}: peak {:.4e} at {:.4e} D {:.4} fin {:.4} failed {} upd {} unrel {} miss {} {:.3e} {:?}", r.peak_stress_pa, r.strain_at_peak, r.damage_at_peak, r.final_damage, r.failed, r.updates, r.unreliable_steps, r.control_misses, r.max_control_residual_pa, t.elapsed()),
                Err(e) => println!("{name} {rate}: {e}"),
            }
        }
    }
}
