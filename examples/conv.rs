use tonge_ramesh::driver::*;
use tonge_ramesh::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = &args[1]; let rate: f64 = args[2].parse().unwrap();
    for de in [args.get(3).map(|s| s.parse().unwrap()).unwrap_or(2e-5)] {
        for tol in [1e-4] {
            let mut p = Params::preset(name).unwrap();
            p.set("damage_tolerance", tol).unwrap();
            let m = Material::new(p).unwrap();
            let t = std::time::Instant::now();
            let r = run_point(&m, &Path::UniaxialStress, &DriverOptions { rate, strain_increment: de, ..Default::default() }).unwrap();
            println!("de {de:e} tol {tol:e}: peak {:.5e} D@peak {:.4} upd {} unrel {} miss {} {:?}", r.peak_stress_pa, r.damage_at_peak, r.updates, r.unreliable_steps, r.control_misses, t.elapsed());
        }
    }
}
