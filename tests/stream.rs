//! Streamed output (docs/outputs.md, "What is streamed"): the number format, plans streamed to
//! trajectory.csv byte for byte as collected, figures accumulated as the rows pass, and nothing
//! left behind by a plan that fails midway.
mod common;

use std::path::Path;
use std::process::Command;
use std::sync::Arc;

use rpl::output::atomic::Batch;
use rpl::output::csv_io::{
    TrajectoryFile, TrajectoryFiles, format_f64, push_f64, read_trajectory, trajectory_bytes,
};
use rpl::plan::metrics::{Figures, Objective, summarize};
use rpl::plan::{PlanOptions, PlanOutput, PlannerKind};
use rpl::reactionless::{Problem, plan_law_into};
use rpl::scenario::{self, Override, Scenario};
use rpl::trajectory::{Discard, Sample, SampleSink, Summary};

fn shipped(name: &str, sets: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"));
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    scenario::load(&path, &overrides).unwrap()
}

/// The spelling trajectory.csv has always had: Rust's `Display`, exponent notation outside
/// 1e-5 ≤ |x| < 1e16.
fn display_spelling(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-5..1e16).contains(&a) { format!("{x}") } else { format!("{x:e}") }
}

#[test]
fn numbers_are_spelled_as_display_spells_them_and_read_back_exactly() {
    // exactly halfway between two 17-digit decimals (…412.2 and …412.3): zmij rounds to even,
    // Display up
    let tie = 1147037793880412.0 + 0.25;
    let mut cases = vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.1,
        1e-5,
        1e-7,
        1.5e-13,
        1e15,
        1e16,
        123456789012345680.0,
        9999999999999998.0,
        0.30000000000000004,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        f64::EPSILON,
        2.0f64.powi(53),
        30.0,
        tie,
        -tie,
        2.0f64.powi(51) + 0.75,
        2.0f64.powi(60) + 2.0f64.powi(8),
    ];
    // the neighbours of the notation's bounds
    for b in [1e-5, 1e16] {
        let bits = f64::to_bits(b);
        cases.extend([f64::from_bits(bits - 1), f64::from_bits(bits + 1)]);
    }
    // random bit patterns (every exponent), and random values of a plan's magnitudes
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for _ in 0..200_000 {
        let x = f64::from_bits(next());
        if x.is_finite() {
            cases.push(x);
        }
        let m = (next() >> 11) as f64 / (1u64 << 53) as f64;
        let e = (next() % 40) as i32 - 20;
        cases.push((m - 0.5) * 10f64.powi(e));
        cases.push(((next() % 2_000_001) as f64 - 1e6) / 1e3);
    }
    let (mut line, mut digits) = (Vec::new(), zmij::Buffer::new());
    for &x in &cases {
        let want = display_spelling(x);
        assert_eq!(format_f64(x), want, "{x:?}");
        line.clear();
        push_f64(&mut line, &mut digits, x);
        assert_eq!(line, want.as_bytes(), "{x:?}");
        assert_eq!(want.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x:?}");
    }
    assert_eq!(format_f64(f64::NAN), "NaN");
    assert_eq!(format_f64(f64::NEG_INFINITY), "-inf");
    assert_eq!([format_f64(1.0), format_f64(-0.0), format_f64(1e-7)], ["1", "-0", "1e-7"]);
    assert_eq!(format_f64(-tie), "-1147037793880412.3");
    assert_eq!(zmij::Buffer::new().format(-tie), "-1147037793880412.2");
}

/// `planner` on `sc` with its rows going where `options` says.
fn plan(sc: &Scenario, planner: PlannerKind, options: &PlanOptions) -> PlanOutput {
    planner.planner().plan(&Problem::new(sc), options).unwrap()
}

/// A summary with the wall time zeroed, every figure compared by its bits.
fn figures(s: &Summary) -> String {
    format!("{:?}", Summary { solve_seconds: 0.0, ..s.clone() })
}

#[test]
fn a_streamed_plan_is_the_collected_plan_byte_for_byte() {
    let sc = shipped("paper", &["plan.samples=1001"]);
    for &kind in PlannerKind::ALL {
        let collected = plan(&sc, kind, &PlanOptions::default());
        let bytes = trajectory_bytes(&collected.trajectory).unwrap();
        assert_eq!(collected.trajectory.samples.len(), 1001);
        assert!(collected.rows.is_none());
        // the figures accumulated as the rows passed are those of the whole trajectory
        let problem = Problem::new(&sc);
        let s = &collected.summary;
        let whole = summarize(
            &problem,
            kind,
            s.status,
            &collected.trajectory,
            Objective::KeIntegral,
            s.iterations,
            s.solve_seconds,
        );
        let without_objective = |s: &Summary| figures(&Summary { objective: None, ..s.clone() });
        assert_eq!(without_objective(&whole), without_objective(s), "{kind}");
        let of = Figures::of(&problem, &collected.trajectory);
        assert_eq!(Some(of.ke_integral()), s.ke_integral);
        assert_eq!((of.rows(), of.non_finite(), of.bound_violation()), (1001, None, None));

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(kind.as_str()).join("trajectory.csv");
        let files = Arc::new(TrajectoryFiles { path: path.clone() });
        let mut streamed = plan(&sc, kind, &PlanOptions::default().with_sinks(files));
        assert!(streamed.trajectory.samples.is_empty(), "{kind}: nothing held");
        assert_eq!(figures(&streamed.summary), figures(&collected.summary), "{kind}");
        assert!(!path.exists(), "{kind}: not visible before the commit");
        let file = streamed.rows.take().unwrap().downcast::<TrajectoryFile>().unwrap();
        let mut batch = Batch::new();
        batch.add_staged(file.finish().unwrap());
        batch.commit().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), bytes, "{kind}");
        assert_eq!(
            common::files_under(dir.path()),
            std::slice::from_ref(&path),
            "{kind}: no temporaries"
        );
        assert_eq!(read_trajectory(&path).unwrap(), collected.trajectory, "{kind}");

        // rows dropped as they pass: the same summary
        let dropped = plan(&sc, kind, &PlanOptions::default().with_sinks(Arc::new(Discard)));
        assert_eq!(figures(&dropped.summary), figures(&collected.summary), "{kind}");
        assert!(dropped.trajectory.samples.is_empty() && dropped.rows.is_some());
    }
}

#[test]
fn a_stream_that_is_not_finished_leaves_no_file() {
    let sc = shipped("paper", &["plan.samples=201"]);
    let whole = plan(&sc, PlannerKind::Nominal, &PlanOptions::default()).trajectory;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trajectory.csv");
    let push_all = |file: &mut TrajectoryFile, rows: &[Sample]| {
        for s in rows {
            file.push(s.clone()).unwrap();
        }
    };
    // dropped midway (an error elsewhere, a candidate not kept)
    let mut file =
        TrajectoryFile::create(&path, whole.n_joints, whole.n_arms, whole.space).unwrap();
    push_all(&mut file, &whole.samples[..100]);
    assert_eq!(common::files_under(dir.path()).len(), 1, "the temporary");
    drop(file);
    assert!(common::files_under(dir.path()).is_empty());
    // finished but never committed
    let mut file =
        TrajectoryFile::create(&path, whole.n_joints, whole.n_arms, whole.space).unwrap();
    push_all(&mut file, &whole.samples);
    drop(file.finish().unwrap());
    assert!(common::files_under(dir.path()).is_empty());
    // a row that is not a number: the stream stops there and refuses to finish
    let mut rows = whole.samples.clone();
    rows[7].parts_mut().tau[2] = f64::NAN;
    let mut file =
        TrajectoryFile::create(&path, whole.n_joints, whole.n_arms, whole.space).unwrap();
    push_all(&mut file, &rows);
    let e = file.finish().unwrap_err().to_string();
    let want = format!("trajectory column tau3 is NaN at t = {} (row 8)", rows[7].t);
    assert_eq!(e, format!("numerical_error: {want}"));
    assert!(common::files_under(dir.path()).is_empty());
}

#[test]
fn rows_prepared_beside_the_integration_are_the_rows_formatted_in_order() {
    let sc = shipped("paper", &["plan.samples=201"]);
    let whole = plan(&sc, PlannerKind::Nominal, &PlanOptions::default()).trajectory;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trajectory.csv");
    let create = |rows: &[Sample]| {
        let mut file =
            TrajectoryFile::create(&path, whole.n_joints, whole.n_arms, whole.space).unwrap();
        let preparer = file.preparer().expect("a planar file prepares its rows");
        for s in rows {
            // prepared before the running energy is known: the energy goes in at push
            let mut early = s.clone();
            early.energy = f64::NAN;
            let text = preparer.prepare(&early).expect("a finite row is prepared");
            file.push_prepared(s.clone(), text).unwrap();
        }
        file.finish()
    };
    let mut batch = Batch::new();
    batch.add_staged(create(&whole.samples).unwrap());
    batch.commit().unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), trajectory_bytes(&whole).unwrap());

    // an energy that is not finite: the message of the rows formatted in order
    let mut rows = whole.samples.clone();
    rows[4].energy = f64::INFINITY;
    let e = create(&rows).unwrap_err().to_string();
    let want = format!("trajectory column energy is inf at t = {} (row 5)", rows[4].t);
    assert_eq!(e, format!("numerical_error: {want}"));
    // a row with another value that is not finite, or of the wrong size, is left to push
    let file = TrajectoryFile::create(&path, whole.n_joints, whole.n_arms, whole.space).unwrap();
    let preparer = file.preparer().unwrap();
    let mut bad = whole.samples[3].clone();
    bad.parts_mut().tau[1] = f64::NAN;
    assert!(preparer.prepare(&bad).is_none());
    let other = TrajectoryFile::create(&path, whole.n_joints + 1, whole.n_arms, whole.space);
    assert!(other.unwrap().preparer().unwrap().prepare(&whole.samples[3]).is_none());
    // spatial rows are formatted in order (their quaternion signs follow the row before)
    let spatial = TrajectoryFile::create(&path, 14, 2, rpl::trajectory::Space::Spatial).unwrap();
    assert!(spatial.preparer().is_none());
    drop((file, spatial));
    assert!(common::files_under(dir.path()).iter().all(|p| p == &path), "no temporaries");
}

#[test]
fn rows_come_in_time_order_and_stop_at_the_first_error() {
    let sc = shipped("paper", &["plan.samples=1001"]);
    let problem = Problem::new(&sc);
    let law = rpl::plan::nominal::Constant(&sc.plan.zeta);
    let whole = plan(&sc, PlannerKind::Nominal, &PlanOptions::default()).trajectory;
    let mut seen = Vec::new();
    plan_law_into(&problem, &law, None, &mut |s, _| {
        seen.push(s);
        Ok(())
    })
    .unwrap();
    assert_eq!(seen, whole.samples);
    // a sink failing at row 300 (a full disk): its error, and no row after it
    let mut count = 0usize;
    let e = plan_law_into(&problem, &law, None, &mut |s, _| {
        count += 1;
        if count == 300 {
            return Err(rpl::Error::Failed { status: "x".into(), message: format!("t = {}", s.t) });
        }
        Ok(())
    })
    .unwrap_err();
    assert_eq!(count, 300);
    assert_eq!(e.to_string(), format!("x: t = {}", whole.samples[299].t));
}

/// The nominal law, counting its evaluations (RK4 stages and samples).
struct Counting<'a>(rpl::plan::nominal::Constant<'a>, std::sync::atomic::AtomicUsize);

impl rpl::reactionless::ZetaLaw for Counting<'_> {
    fn open_loop_into<D: rpl::model::Scalar>(&self, t: D, zeta: &mut Vec<D>) -> bool {
        self.1.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.0.open_loop_into(t, zeta)
    }
}

#[test]
fn the_integration_stops_soon_after_the_sink_fails() {
    use std::sync::atomic::Ordering::Relaxed;
    let sc = shipped("paper", &["plan.samples=12001"]);
    let problem = Problem::new(&sc);
    let law = Counting(rpl::plan::nominal::Constant(&sc.plan.zeta), Default::default());
    plan_law_into(&problem, &law, None, &mut |_, _| Ok(())).unwrap();
    let whole = law.1.swap(0, Relaxed);
    // 12,000 steps of four stages, the rates at the last time, and 12,001 samples
    assert_eq!(whole, 4 * 12_000 + 1 + 12_001);
    let e = plan_law_into(&problem, &law, None, &mut |s, _| {
        if s.t >= 1.0 {
            Err(rpl::Error::failed(rpl::trajectory::Status::NumericalError, "full"))
        } else {
            Ok(())
        }
    })
    .unwrap_err();
    assert!(e.to_string().contains("full"), "{e}");
    // the rows in flight when the sink failed (at most 32 blocks of 64) were still integrated,
    // not the remaining ~29 s
    let stopped = law.1.load(Relaxed);
    assert!(stopped < whole / 4, "{stopped} of {whole} evaluations after a failure at t = 1 s");
}

#[test]
fn a_plan_that_fails_midway_leaves_no_trajectory_and_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/singular.toml");
    let res = Command::new(env!("CARGO_BIN_EXE_rpl"))
        .args(["plan", scenario.to_str().unwrap(), "--planner", "nominal", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(res.status.code(), Some(1), "{}", String::from_utf8_lossy(&res.stderr));
    let names: Vec<String> = common::files_under(&out)
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    assert!(names.contains(&"summary.csv".into()) && names.contains(&"scenario.toml".into()));
}
