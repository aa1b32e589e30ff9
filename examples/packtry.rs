use demlab::pack::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a[1].parse().unwrap();
    let phi: f64 = a[2].parse().unwrap();
    let env = Envelope {
        radius: 0.0127,
        height: 0.0508,
    };
    let t = std::time::Instant::now();
    let p = pack(&PackRequest {
        envelope: env,
        spheres: n,
        radius_ratio: a[3].parse().unwrap(),
        solid_fraction: phi,
        seed: 1,
    })
    .unwrap();
    let el = t.elapsed().as_secs_f64();
    let s = stats(&p, &env, 0.1);
    println!(
        "n={n} phi={phi} t={el:.1}s P={:.3} Nc={:.2} alpha={:.2} maxov={:.3} maxgap={:.3} skin={} prot={:.3}",
        s.porosity,
        s.coordination,
        s.alpha,
        s.max_overlap,
        s.max_gap,
        s.skin_spheres,
        s.max_protrusion
    );
    let skin_area: f64 = p
        .radius
        .iter()
        .zip(&p.skin)
        .filter(|(_, s)| **s)
        .map(|(r, _)| std::f64::consts::PI * r * r)
        .sum();
    println!(
        "skin area / lateral = {:.3}  hist={:?}",
        skin_area / env.lateral_area(),
        s.coordination_histogram
    );
}
