//! The robot-scaled default smoothing weight (docs/planners.md "The smoothing weight"): planar
//! robots and the paper robot written as URDF keep w = 10, the 14-DOF spatial robot gets the
//! weight its lighter wrists call for, the horizon enters as T², and an explicit
//! `optimal.smoothing` always wins.

use std::path::Path;

use rpl::plan::optimal::smoothing_weight;
use rpl::reactionless::Problem;
use rpl::scenario::{self, Override, Scenario};

fn load(name: &str, sets: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name);
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    scenario::load(&path, &overrides).unwrap()
}

fn weight(name: &str, sets: &[&str]) -> f64 {
    smoothing_weight(&Problem::new(&load(name, sets)))
}

#[test]
fn the_default_weight_scales_with_the_robot_and_the_horizon() {
    for name in ["paper.toml", "three_arms.toml", "four_links.toml", "one_arm.toml"] {
        assert_eq!(weight(name, &[]), 10.0, "{name}");
        assert_eq!(weight(name, &["plan.horizon=20"]), 10.0, "{name}");
    }
    // the shipped paper_urdf.toml sets the paper's 10; without it, the default gives 10 at
    // T = 30 s, and 10 (T/30 s)² on the paper robot's inertia at other horizons
    let dir = tempfile::tempdir().unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let toml = std::fs::read_to_string(shipped.join("paper_urdf.toml")).unwrap();
    assert_eq!(toml.matches("smoothing = 10.0\n").count(), 1);
    std::fs::write(dir.path().join("paper_urdf.toml"), toml.replace("smoothing = 10.0\n", ""))
        .unwrap();
    std::fs::copy(shipped.join("paper_urdf.urdf"), dir.path().join("paper_urdf.urdf")).unwrap();
    let path = dir.path().join("paper_urdf.toml");
    let default = |sets: &[&str]| {
        let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        let sc = scenario::load(&path, &overrides).unwrap();
        assert_eq!(sc.optimal.smoothing, None);
        smoothing_weight(&Problem::new(&sc))
    };
    assert_eq!(default(&[]), 10.0);
    assert_eq!(default(&["plan.horizon=20"]), 4.44);
    assert_eq!(weight("paper_urdf.toml", &["plan.horizon=20"]), 10.0);
    // λ_min H(θ0) = 8.608e-3 kg·m² against the paper robot's 0.5622: 0.15310…
    assert_eq!(weight("spatial_dual_arm.toml", &[]), 0.153);
    assert_eq!(weight("spatial_dual_arm.toml", &["plan.horizon=45"]), 0.344);
    for name in ["paper.toml", "spatial_dual_arm.toml"] {
        assert_eq!(weight(name, &["optimal.smoothing=2.5"]), 2.5, "{name}");
    }
}
