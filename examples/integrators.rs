//! Compares the two damage integrators on the uniaxial-stress peak strength and cost.
use tonge_ramesh::driver::*;
use tonge_ramesh::*;
fn main() {
    for name in ["basalt", "pyrex"] {
        for rate in [1e-2, 1.0, 1e3, 1e4] {
            for integ in [0.0, 1.0] {
                for tol in [1e-4, 1e-6] {
                    let mut p = Params::preset(name).unwrap();
                    p.set("integrator", integ).unwrap();
                    p.set("damage_tolerance", tol).unwrap();
                    let m = Material::new(p).unwrap();
                    let t = std::time::Instant::now();
                    let r = run_point(&m, &Path::UniaxialStress, &DriverOptions { rate, ..Default::default() }).unwrap();
                    println!("{name} {rate:.0e} integrator {integ} tol {tol:.0e}: peak {:.2} MPa D {:.4} updates {} unreliable {} {:.3} s", r.peak_stress_pa / 1e6, r.damage_at_peak, r.updates, r.unreliable_steps, t.elapsed().as_secs_f64());
                }
            }
        }
    }
}
