use hexa_sim::firmware::gestures::{features::*, GestureModel};
fn main() {
    let m = GestureModel::load(std::path::Path::new("/tmp/gest/model.json")).unwrap();
    let ws = hexa_sim::skeleton_csv::read_windows(std::fs::File::open("/tmp/gest/test.csv").unwrap()).unwrap();
    let mut s: Vec<(f64, String, String)> = Vec::new();
    for w in &ws {
        let f = fill_lost(&w.frames);
        for j in f.iter().step_by(3) {
            s.push((m.kernel.score(&human_features(j)), w.label.clone().unwrap(), w.person.clone()));
        }
    }
    let hist = |lab: &str| {
        let mut v: Vec<f64> = s.iter().filter(|x| (x.1 == "noise") == (lab == "noise")).map(|x| x.0).collect();
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p) as usize];
        println!("{lab}: n {} q0 {:.3} q1% {:.3} q5% {:.3} q50 {:.3} q95 {:.3} q99 {:.3} max {:.3}", v.len(), q(0.0), q(0.01), q(0.05), q(0.5), q(0.95), q(0.99), q(1.0));
    };
    hist("human"); hist("noise");
    println!("band {:?}", m.kernel.band);
    let mut per: std::collections::BTreeMap<String, (usize, usize)> = Default::default();
    for x in &s { if x.1 != "noise" { let e = per.entry(x.2.clone()).or_default(); e.0 += 1; if m.kernel.is_human(x.0) { e.1 += 1; } } }
    println!("{per:?}");
}
