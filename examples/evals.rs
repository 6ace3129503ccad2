use tonge_ramesh::*;
fn main() {
    let m = Material::preset("basalt").unwrap();
    let mut state = vec![0.0; m.state_len()];
    m.init_state(&mut state).unwrap();
    let rate = 1e4; let de = 2e-5; let dt = de / rate;
    let f = |e: f64| [(-e).exp(), 0.0, 0.0, 0.0, (0.26 * e).exp(), 0.0, 0.0, 0.0, (0.26 * e).exp()];
    let mut e = 0.0; let mut sig = [0.0; 6];
    let (mut n, mut ev, mut sub) = (0u64, 0u64, 0u64);
    let t = std::time::Instant::now();
    while e < 0.03 {
        let info = m.update(dt, &f(e), &f(e + de), &mut sig, &mut state).unwrap();
        n += 1; ev += info.evaluations as u64; sub += info.substeps as u64;
        if n % 100 == 0 { println!("e {:.4} D {:.4} evals {} sub {} s11 {:.3e}", e, state[m.layout().damage.unwrap()], info.evaluations, info.substeps, sig[0]); }
        if state[m.layout().failed.unwrap()] != 0.0 { break; }
        e += de;
    }
    println!("updates {n} evals {ev} substeps {sub} avg time {:?}", t.elapsed() / n as u32);
}
