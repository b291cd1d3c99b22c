//! SCRATCH (reverted by the next commit): the variants of docs/math.md 4d item 7 (second set: sustained arming `at`, deficit test `eff`, `fz=2`).
//! `VARIANTS="w=10,a=20,arm=1;rl=60" cargo test -p e2e-tests --release --test zz_scratch_failure sweep -- --nocapture`;
//! `V=w=10,a=20 cargo test ... terms` writes the per-term log to /tmp/failscratch/terms.txt.
#![allow(missing_docs, clippy::all)]
use controller_core::{Controller, StepInput, StepOutput, Telemetry};
use plant_sim::metrics::{log_metrics, JointMetrics, Windows};
use plant_sim::{run, RunId, Scenario};
use std::cell::RefCell;

thread_local! { static ROWS: RefCell<Vec<String>> = RefCell::new(Vec::new()); }

struct Probe<C>(C);
impl<C: Controller<f64, 2>> Controller<f64, 2> for Probe<C> {
    fn step(&mut self, i: &StepInput<f64, 2>) -> StepOutput<f64, 2> {
        let o = self.0.step(i);
        let t = &o.terms;
        ROWS.with(|r| r.borrow_mut().push(format!(
            "{:.3} u {:.1} {:.1} eq {:.1} {:.1} lin {:.1} {:.1} sw {:.1} {:.1} obs {:.1} {:.1} s {:.3} {:.3} e {:.4} {:.4} k1 {:.2} {:.2}",
            i.t, o.torque[0], o.torque[1], t.equivalent[0], t.equivalent[1], t.linear[0], t.linear[1],
            t.switching[0], t.switching[1], t.observer[0], t.observer[1], o.s[0], o.s[1], o.e1[0], o.e1[1], o.gain1[0], o.gain1[1])));
        o
    }
    fn reset(&mut self) { self.0.reset() }
    fn sample_time(&self) -> f64 { self.0.sample_time() }
    fn telemetry(&self) -> Telemetry { self.0.telemetry() }
}

fn headline(sc: &Scenario, id: RunId) -> Option<(f64, f64)> {
    let mut c = sc.controller::<f64>(id).unwrap_or_else(|e| panic!("{id}: {e}"));
    let log = run(&sc.plant_setup(), &mut c, id.as_str()).ok()?;
    let windows = Windows { fault_onset: sc.fault.first().map_or(3.0, |f| f.window().0), ..Windows::paper(sc.timing.duration) };
    let m: [JointMetrics; 2] = log_metrics(&log, sc.phi(id), &windows, id.has_observer());
    let e = m[0].e_max_1s.max(m[1].e_max_1s);
    let tv = m[0].tv_1s.max(m[1].tv_1s);
    (e.is_finite() && tv.is_finite() && e <= 1.0).then_some((e, tv))
}

#[test]
fn terms() {
    let mut sc = e2e_tests::scenario(&std::env::var("SC").unwrap_or("actuator_failure".into()));
    if let Ok(v) = std::env::var("V") { if !v.is_empty() { apply(&mut sc, &v); } }
    let c = sc.controller::<f64>(RunId::OFASTSMC_DIGITAL).unwrap();
    let mut p = Probe(c);
    let _ = run(&sc.plant_setup(), &mut p, "x");
    ROWS.with(|r| {
        let r = r.borrow();
        let mut out = String::new();
        for (k, l) in r.iter().enumerate() { if k >= std::env::var("K0").map_or(1000, |v| v.parse().unwrap()) { out.push_str(l); out.push('\n'); } }
        std::fs::write("/tmp/failscratch/terms.txt", out).unwrap();
    });
}

fn variants() -> Vec<(String, Box<dyn Fn(&mut Scenario)>)> {
    let spec = std::env::var("VARIANTS").unwrap_or_default();
    let mut v: Vec<(String, Box<dyn Fn(&mut Scenario)>)> = vec![("base".into(), Box::new(|_: &mut Scenario| {}))];
    for s in spec.split(';').filter(|s| !s.is_empty()) {
        let s2 = s.to_string();
        v.push((s.to_string(), Box::new(move |sc: &mut Scenario| apply(sc, &s2))));
    }
    v
}
fn apply(sc: &mut Scenario, s: &str) {
    for kv in s.split(',') {
        let (k, val) = kv.split_once('=').unwrap();
        let x: f64 = val.parse().unwrap();
        let p = &mut sc.ofastsmc;
        match k {
            "reach_bound" => p.reach_bound = x,
            "rl" => p.reaching_limit = x,
            "w" => p.replan_omega = x,
            "a" => p.replan_accel = x,
            "g" => p.replan_grow = x,
            "arm" => p.replan_arm = x,
            "th" => p.replan_th = x,
            "at" => p.replan_arm_time = x,
            "eff" => p.replan_eff = x,
            "fz" => p.replan_freeze = x,
            "rate" => p.rate_limit = x,
            "hold" => p.hold_gains_at_bound = x,
            "ob" => p.observer_bound = x,
            "psi" => p.psi_max = x,
            _ => panic!("unknown {k}"),
        }
    }
}

#[test]
fn sweep() {
    let dir = e2e_tests::workspace_root().join("scenarios");
    let mut v: Vec<(String, Scenario)> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| (p.file_stem().unwrap().to_string_lossy().into_owned(), Scenario::load(&p).unwrap())).collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    let others = [RunId::AGITSMC, RunId::PID, RunId::COMPUTED_TORQUE, RunId::SMC, RunId::STA];
    let vars = variants();
    let mut out = String::new();
    for (name, sc) in &v {
        let o: Vec<(f64, f64)> = others.iter().filter_map(|&id| headline(sc, id)).collect();
        let eb = o.iter().map(|o| o.0).fold(f64::INFINITY, f64::min);
        let tb = o.iter().map(|o| o.1).fold(f64::INFINITY, f64::min);
        for (vn, f) in &vars {
            let mut sc2 = sc.clone();
            f(&mut sc2);
            let line = match headline(&sc2, RunId::OFASTSMC_DIGITAL) {
                Some((e, tv)) => format!("{name:20} {vn:30} e {e:.3e} (x{:.3} lim 1.5{}) tv {tv:.3} (x{:.3} lim 2{})\n",
                    e / eb, if e <= 1.5*eb {""} else {" FAIL"}, tv / tb, if tv <= 2.0*tb {""} else {" FAIL"}),
                None => format!("{name:20} {vn:30} DIVERGED\n"),
            };
            print!("{line}");
            out.push_str(&line);
        }
    }
    std::fs::write(std::env::var("OUT").unwrap_or("/tmp/failscratch/sweep.txt".into()), out).unwrap();
}

#[test]
fn at_bound() {
    let dir = e2e_tests::workspace_root().join("scenarios");
    let mut v: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    v.sort();
    for p in v {
        let mut sc = Scenario::load(&p).unwrap();
        if let Ok(x) = std::env::var("V") { apply(&mut sc, &x); }
        let b = sc.ofastsmc.observer_bound;
        let mut c = sc.controller::<f64>(RunId::OFASTSMC_DIGITAL).unwrap();
        let Ok(log) = run(&sc.plant_setup(), &mut c, "x") else { println!("{:?} diverged", p.file_stem()); continue };
        let mut s = String::new();
        for j in 0..2 {
            let ts: Vec<f64> = log.rows.iter().filter(|r| r.tau_hat[j].abs() >= b * (1.0 - 1e-9)).map(|r| r.t).collect();
            if let (Some(a), Some(z)) = (ts.first(), ts.last()) {
                s += &format!(" j{}: {} samples in [{a:.3}, {z:.3}]", j + 1, ts.len());
            }
        }
        println!("{:20} {s}", p.file_stem().unwrap().to_string_lossy());
    }
}
