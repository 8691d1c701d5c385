//! The solver's state after a fixed number of steps, bit for bit, against a stored
//! reference (`tests/reference/stored-state.txt`).
//!
//! The solver's refactors must keep the same bits: splitting a stage into functions,
//! moving a loop or sharing code between preconditioners must not change one rounding.
//! Each case runs a built-in scenario for a fixed number of steps and hashes (64-bit
//! FNV-1a) every particle's position, velocity, pressure, kind, number density,
//! concentration and free-surface flag, with the step count and the time; one hash per
//! field says which one moved, and the first particle's values are written out in full.
//!
//! The particles are hashed in id order (the solver keeps its arrays in cell order).
//!
//! `UPDATE_REFERENCE=1 cargo test --release -p sediment-mps-core --test stored_state`
//! rewrites the reference; do that only for a change that is meant to change the results,
//! and say so in its commit. (The bits are those of this platform's floating point and
//! libm; the run is the same on any number of threads.)

use sediment_mps_core::linalg::Preconditioner;
use sediment_mps_core::scenario::{Scenario, builtin};
use sediment_mps_core::solver::{Kind, Solver, State};
use std::collections::BTreeMap;

const REFERENCE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/reference/stored-state.txt"
);

/// 64-bit FNV-1a over the little-endian bytes of the values it is fed.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

/// One case: a built-in scenario, optionally with another preconditioner, run for `steps`.
struct Case {
    label: &'static str,
    scenario: &'static str,
    preconditioner: Option<Preconditioner>,
    steps: u64,
}

const CASES: &[Case] = &[
    // The default preconditioner, IC(0).
    Case {
        label: "dam-break",
        scenario: "dam-break",
        preconditioner: None,
        steps: 40,
    },
    // MIC(0)'s line was rewritten once, on purpose: when MIC(0) came to share IC(0)'s
    // factor L Lᵀ and triangular solves (it had its own L U form, whose bits no shared
    // code can give).
    Case {
        label: "dam-break-mic",
        scenario: "dam-break",
        preconditioner: Some(Preconditioner::ModifiedIncompleteCholesky),
        steps: 40,
    },
    Case {
        label: "dam-break-jacobi",
        scenario: "dam-break",
        preconditioner: Some(Preconditioner::Jacobi),
        steps: 40,
    },
    // The paper's case (auto: the envelope Cholesky factor at this size): two phases, and
    // the solid particles falling out of the opened hopper.
    Case {
        label: "gotoh-fredsoe-2000",
        scenario: "gotoh-fredsoe-2000",
        preconditioner: None,
        steps: 60,
    },
];

fn run(case: &Case) -> State {
    let text = builtin(case.scenario).expect("a built-in scenario");
    let scenario = Scenario::from_toml(text, case.scenario).expect("valid scenario");
    let mut setup = scenario.setup();
    if let Some(pre) = case.preconditioner {
        setup.params.ppe_preconditioner = pre;
    }
    let start = setup.state.clone();
    let mut state = setup.state;
    let mut solver = Solver::new(setup.params);
    for _ in 0..case.steps {
        solver
            .step(&mut state)
            .unwrap_or_else(|e| panic!("{}: {e}", case.label));
    }
    // The solver keeps its arrays in cell order; the state is hashed in id order, the
    // order the frames show (ids are the start's indices).
    state.particles = state.particles.in_id_order();
    let was = |i: usize| state.particles.id[i] as usize;
    // The cases must exercise what they are for: fluid that moves, and in the paper's
    // case solid particles that fall.
    let moved = (0..state.particles.len())
        .filter(|&i| state.particles.kind[i] == Kind::Liquid)
        .any(|i| state.particles.pos[i] != start.particles.pos[was(i)]);
    assert!(moved, "{}: the liquid did not move", case.label);
    if case.scenario == "gotoh-fredsoe-2000" {
        let solid = state.particles.count(Kind::Solid);
        assert!(solid > 0, "{}: no solid particles", case.label);
        // Fallen by more than a tenth of d0 (1 mm).
        let fell = (0..state.particles.len())
            .filter(|&i| state.particles.kind[i] == Kind::Solid)
            .filter(|&i| start.particles.pos[was(i)].y - state.particles.pos[i].y > 1e-3)
            .count();
        assert!(
            fell * 2 > solid,
            "{}: only {fell} of {solid} solid particles fell by 1 mm",
            case.label
        );
    }
    state
}

/// The line of the reference file for a case's final state.
fn describe(label: &str, s: &State) -> String {
    let p = &s.particles;
    let mut fields: Vec<(&str, Fnv)> = [
        "pos",
        "vel",
        "pressure",
        "kind",
        "number_density",
        "concentration",
        "free_surface",
    ]
    .into_iter()
    .map(|name| (name, Fnv::new()))
    .collect();
    for i in 0..p.len() {
        fields[0].1.f64(p.pos[i].x);
        fields[0].1.f64(p.pos[i].y);
        fields[1].1.f64(p.vel[i].x);
        fields[1].1.f64(p.vel[i].y);
        fields[2].1.f64(p.pressure[i]);
        fields[3].1.bytes(&[p.kind[i] as u8]);
        fields[4].1.f64(p.number_density[i]);
        fields[5].1.f64(p.concentration[i]);
        fields[6].1.bytes(&[p.free_surface[i] as u8]);
    }
    let mut all = Fnv::new();
    all.u64(s.step);
    all.f64(s.time);
    all.u64(p.len() as u64);
    for (_, h) in &fields {
        all.u64(h.0);
    }
    let mut line = format!(
        "{label} step={} time={:#018x} particles={} all={:016x}",
        s.step,
        s.time.to_bits(),
        p.len(),
        all.0
    );
    for (name, h) in &fields {
        line += &format!(" {name}={:016x}", h.0);
    }
    if !p.is_empty() {
        line += &format!(
            " first_pos={:?},{:?} first_vel={:?},{:?} first_pressure={:?}",
            p.pos[0].x, p.pos[0].y, p.vel[0].x, p.vel[0].y, p.pressure[0]
        );
    }
    line
}

fn fields(line: &str) -> (String, BTreeMap<String, String>) {
    let mut words = line.split_whitespace();
    let label = words.next().unwrap_or_default().to_string();
    let map = words
        .filter_map(|w| w.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    (label, map)
}

#[test]
fn the_state_after_a_fixed_number_of_steps_has_the_stored_bits() {
    let lines: Vec<String> = CASES.iter().map(|c| describe(c.label, &run(c))).collect();
    if std::env::var_os("UPDATE_REFERENCE").is_some() {
        let mut text = String::from(
            "# The solver's state after a fixed number of steps, hashed field by field\n\
             # (64-bit FNV-1a of the f64 bits); written by tests/stored_state.rs with\n\
             # UPDATE_REFERENCE=1. One line per case.\n",
        );
        for l in &lines {
            text += l;
            text.push('\n');
        }
        std::fs::write(REFERENCE, text).expect("write the reference");
    }
    let stored = std::fs::read_to_string(REFERENCE)
        .expect("tests/reference/stored-state.txt (UPDATE_REFERENCE=1 writes it)");
    let stored: BTreeMap<String, BTreeMap<String, String>> = stored
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(fields)
        .collect();
    let mut problems = Vec::new();
    for (case, line) in CASES.iter().zip(&lines) {
        let (_, now) = fields(line);
        let Some(then) = stored.get(case.label) else {
            problems.push(format!("{}: not in the reference", case.label));
            continue;
        };
        let differing: Vec<String> = now
            .iter()
            .filter(|(k, v)| then.get(*k) != Some(v))
            .map(|(k, v)| {
                format!(
                    "{k}: stored {}, now {v}",
                    then.get(k).map_or("(none)", String::as_str)
                )
            })
            .collect();
        if !differing.is_empty() {
            problems.push(format!(
                "{} after {} steps differs:\n    {}",
                case.label,
                case.steps,
                differing.join("\n    ")
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "the solver's bits changed:\n  {}",
        problems.join("\n  ")
    );
}
