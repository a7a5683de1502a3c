//! trajectory.csv / summary.csv writing and typed reading: exact f64 round trips, refusal of
//! non-finite values, and bad-input errors that name the file, line and column.

use std::path::Path;

use proptest::prelude::*;
use rpl::Error;
use rpl::output::csv_io::{
    format_f64, read_summary, read_table, read_trajectory, summary_bytes, trajectory_bytes,
};
use rpl::plan::PlannerKind;
use rpl::trajectory::{
    Sample, SampleParts, Space, Status, Summary, Trajectory, trajectory_columns,
};

/// A trajectory with awkward values: -0, subnormals, tiny and huge magnitudes, integers.
fn awkward(n: usize, a: usize, rows: usize) -> Trajectory {
    awkward_in(n, a, rows, Space::Planar)
}

/// [`awkward`] with the frame columns of `space`.
fn awkward_in(n: usize, a: usize, rows: usize, space: Space) -> Trajectory {
    let special = [
        -0.0,
        0.0,
        5e-324,
        -2.2250738585072014e-308,
        1e-13,
        -3.0000000000000004e-13,
        0.1 + 0.2,
        1.0 / 3.0,
        -1e16,
        1.7976931348623157e308,
        123456789012345680.0,
        2.0,
        -7.5e-6,
        9.99999e-6,
    ];
    let mut k = 0;
    let mut next = || {
        k += 1;
        special[k % special.len()] * if k % 7 == 0 { 1.0 + f64::EPSILON } else { 1.0 }
    };
    let samples = (0..rows)
        .map(|i| {
            Sample::from(SampleParts {
                t: i as f64 * 0.01,
                q: (0..n).map(|_| next()).collect(),
                dq: (0..n).map(|_| next()).collect(),
                ddq: (0..n).map(|_| next()).collect(),
                tau: (0..n).map(|_| next()).collect(),
                zeta: (0..a * space.zeta_per_arm()).map(|_| next()).collect(),
                base: (0..space.frame_len()).map(|_| next()).collect(),
                ee: (0..a).map(|_| (0..space.frame_len()).map(|_| next()).collect()).collect(),
                ke: next(),
                power: next(),
                energy: next(),
            })
        })
        .collect();
    Trajectory { n_joints: n, n_arms: a, space, samples }
}

fn bits(t: &Trajectory) -> Vec<u64> {
    let mut v = Vec::new();
    for s in &t.samples {
        v.push(s.t.to_bits());
        for x in
            s.q().iter().chain(s.dq()).chain(s.ddq()).chain(s.tau()).chain(s.zeta()).chain(s.base())
        {
            v.push(x.to_bits());
        }
        v.extend(s.ee_values().iter().map(|x| x.to_bits()));
        v.extend([s.ke.to_bits(), s.power.to_bits(), s.energy.to_bits()]);
    }
    v
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn summary(planner: &str, status: &str, failed: bool) -> Summary {
    let v = |x: f64| if failed { None } else { Some(x) };
    Summary {
        scenario: "paper".into(),
        planner: PlannerKind::parse(planner).expect("a planner"),
        status: Status::parse(status).expect("a status"),
        horizon: 30.0,
        objective: v(2.775835123456789),
        ke_integral: v(2.775835123456789),
        actuator_energy: v(0.933035),
        peak_power: v(0.0453533),
        final_ke: v(-0.0),
        max_base_rate: v(3.1e-14),
        capture_pos_err: v(1e-12),
        capture_vel_err: v(5e-324),
        peak_joint_rate: v(0.1 + 0.2),
        solve_seconds: 0.0123,
        iterations: if failed { 0 } else { 17 },
    }
}

#[test]
fn trajectory_round_trip_is_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [(6, 2), (7, 2), (3, 1), (12, 3)].map(|(n, a)| (n, a, Space::Planar));
    let spatial = [(14, 2), (7, 1)].map(|(n, a)| (n, a, Space::Spatial));
    for (n, a, space) in cases.into_iter().chain(spatial) {
        let t = awkward_in(n, a, 25, space);
        let bytes = trajectory_bytes(&t).unwrap();
        let text = String::from_utf8(bytes.clone()).unwrap();
        let header = text.lines().next().unwrap();
        assert_eq!(header, trajectory_columns(n, a, space).join(","));
        assert!(!text.contains("NaN") && !text.contains("inf"));
        // -0 keeps its sign, tiny values use exponents instead of 300 zeros.
        assert!(text.contains(",-0,") || text.contains(",-0\n"));
        assert!(text.contains("5e-324"));
        assert!(text.lines().all(|l| l.len() < 4000));
        let p = write(dir.path(), &format!("t{n}_{a}_{space:?}.csv"), &bytes);
        let back = read_trajectory(&p).unwrap();
        assert_eq!((back.n_joints, back.n_arms, back.space), (n, a, space));
        assert_eq!(back.samples.len(), t.samples.len());
        assert_eq!(bits(&back), bits(&t));
        // and writing the read-back trajectory gives the same bytes
        assert_eq!(trajectory_bytes(&back).unwrap(), bytes);
    }
}

#[test]
fn spatial_trajectory_columns_follow_the_frame_layout() {
    let cols = trajectory_columns(2, 1, Space::Spatial);
    let expected = "t,q1,q2,dq1,dq2,ddq1,ddq2,tau1,tau2,zeta1,zeta2,zeta3,\
                    base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,base_vx,base_vy,base_vz,\
                    base_wx,base_wy,base_wz,ee1_x,ee1_y,ee1_z,ee1_qw,ee1_qx,ee1_qy,ee1_qz,ee1_vx,\
                    ee1_vy,ee1_vz,ee1_wx,ee1_wy,ee1_wz,ke,power,energy";
    assert_eq!(cols.join(","), expected);
}

proptest! {
    #[test]
    fn any_finite_f64_round_trips(bits in any::<u64>()) {
        let x = f64::from_bits(bits);
        prop_assume!(x.is_finite());
        let s = format_f64(x);
        let y: f64 = s.parse().unwrap();
        prop_assert_eq!(y.to_bits(), x.to_bits(), "{} -> {}", x, s);
        prop_assert!(s.len() <= 25, "{} is too long", s);
        prop_assert_eq!(&s, &display(x));
    }

    /// Values with few fractional bits, from integers to 1e22: where the exact value can lie
    /// halfway between the two closest short decimals, zmij and `Display` round such a tie
    /// differently, and the text must be `Display`'s.
    #[test]
    fn short_binary_values_are_spelled_as_display_spells_them(
        k in 0u64..(1 << 53),
        p in -12i32..24,
        negative in any::<bool>(),
    ) {
        let x = (k as f64) * 2f64.powi(p) * if negative { -1.0 } else { 1.0 };
        prop_assert_eq!(format_f64(x), display(x));
    }
}

/// Rust's `Display` with the notation switch of docs/outputs.md: plain for 1e-5 ≤ |x| < 1e16
/// and zero, exponent notation otherwise.
fn display(x: f64) -> String {
    if x == 0.0 || (1e-5..1e16).contains(&x.abs()) { format!("{x}") } else { format!("{x:e}") }
}

#[test]
fn ties_are_spelled_as_display_spells_them() {
    // (2^52 + 1 + i)·2^-12 ≈ 1.1e12 has 12 fractional bits; many such values lie exactly halfway
    // between their two closest 17-digit decimals (1099511627776.03125), where zmij alone
    // rounds to even (…6.0312) and `Display` up (…6.0313)
    let ties: Vec<f64> = (0..20_000u64)
        .map(|i| ((1u64 << 52) + 1 + i) as f64 * 2f64.powi(-12))
        .filter(|&x| {
            let mut b = zmij::Buffer::new();
            b.format_finite(x).trim_end_matches(".0") != display(x)
        })
        .collect();
    assert!(ties.len() >= 20, "only {} values where zmij and Display differ", ties.len());
    for x in ties {
        assert_eq!(format_f64(x), display(x), "{x}");
    }
}

#[test]
fn non_finite_values_are_refused_naming_column_and_time() {
    let mut t = awkward(6, 2, 5);
    t.samples[3].parts_mut().ee[6 + 4] = f64::NAN;
    match trajectory_bytes(&t) {
        Err(Error::Failed { status, message }) => {
            assert_eq!(status, "numerical_error");
            assert!(message.contains("ee2_vy"), "{message}");
            assert!(message.contains("t = 0.03"), "{message}");
        }
        other => panic!("expected numerical_error, got {other:?}"),
    }
    let mut t = awkward(6, 2, 5);
    t.samples[0].energy = f64::INFINITY;
    let e = trajectory_bytes(&t).unwrap_err();
    assert!(e.to_string().contains("energy"), "{e}");
    assert!(!e.is_bad_input());

    let mut s = summary("optimal", "converged", false);
    s.peak_power = Some(f64::NAN);
    let e = summary_bytes(&[s]).unwrap_err();
    assert_eq!(e.status(), Some("numerical_error"));
    assert!(e.to_string().contains("peak_power") && e.to_string().contains("optimal"), "{e}");
}

#[test]
fn summary_round_trip_keeps_none_as_empty() {
    let rows = vec![
        summary("nominal", "ok", false),
        summary("local", "ok", false),
        summary("optimal", "singular_jacobian", true),
    ];
    let bytes = summary_bytes(&rows).unwrap();
    let text = String::from_utf8(bytes.clone()).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), Summary::COLUMNS.join(","));
    assert_eq!(lines.nth(2).unwrap(), "paper,optimal,singular_jacobian,30,,,,,,,,,,0.0123,0");
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "summary.csv", &bytes);
    let back = read_summary(&p).unwrap();
    assert_eq!(back.len(), 3);
    for (a, b) in rows.iter().zip(&back) {
        assert_eq!(a.planner, b.planner);
        assert_eq!(a.objective.map(f64::to_bits), b.objective.map(f64::to_bits));
        assert_eq!(a.final_ke.map(f64::to_bits), b.final_ke.map(f64::to_bits));
        assert_eq!(a.capture_vel_err.map(f64::to_bits), b.capture_vel_err.map(f64::to_bits));
    }
    assert_eq!(back, rows);
}

#[test]
fn read_summary_skips_leading_sweep_columns() {
    let dir = tempfile::tempdir().unwrap();
    let body = String::from_utf8(summary_bytes(&[summary("local", "ok", false)]).unwrap()).unwrap();
    let mut lines = body.lines();
    let text = format!("plan.horizon,{}\n25,{}\n", lines.next().unwrap(), lines.next().unwrap());
    let p = write(dir.path(), "summary.csv", text.as_bytes());
    let back = read_summary(&p).unwrap();
    assert_eq!(back, vec![summary("local", "ok", false)]);
}

#[test]
fn reading_errors_are_bad_input_naming_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let good = String::from_utf8(trajectory_bytes(&awkward(6, 2, 4)).unwrap()).unwrap();

    // unparsable value: names file, line and column
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[3].split(',').map(String::from).collect();
    fields[2] = "abc".into(); // q2
    lines[3] = fields.join(",");
    let p = write(dir.path(), "bad_value.csv", (lines.join("\n") + "\n").as_bytes());
    let e = read_trajectory(&p).unwrap_err();
    assert!(e.is_bad_input());
    let m = e.to_string();
    assert!(
        m.contains("bad_value.csv")
            && m.contains("line 4")
            && m.contains("q2")
            && m.contains("abc"),
        "{m}"
    );

    // NaN is refused on reading too
    let p = write(dir.path(), "nan.csv", good.replacen("\n0.01,", "\nNaN,", 1).as_bytes());
    let m = read_trajectory(&p).unwrap_err().to_string();
    assert!(m.contains("line 3") && m.contains("column t") && m.contains("finite"), "{m}");

    // header that is not trajectory_columns
    let p = write(dir.path(), "bad_header.csv", good.replacen("dq3", "dqX", 1).as_bytes());
    let e = read_trajectory(&p).unwrap_err();
    assert!(e.is_bad_input());
    assert!(e.to_string().contains("dqX") && e.to_string().contains("dq3"), "{e}");

    // a short row
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    lines[2] = "0.01,1,2".into();
    let p = write(dir.path(), "short.csv", (lines.join("\n") + "\n").as_bytes());
    let m = read_trajectory(&p).unwrap_err().to_string();
    assert!(m.contains("short.csv") && m.contains("line 3"), "{m}");

    // no data rows, empty file, missing file, invalid UTF-8
    let header_only = good.lines().next().unwrap().to_string() + "\n";
    let p = write(dir.path(), "empty_rows.csv", header_only.as_bytes());
    assert!(read_trajectory(&p).unwrap_err().to_string().contains("no data rows"));
    let p = write(dir.path(), "empty.csv", b"");
    assert!(read_table(&p).unwrap_err().is_bad_input());
    let e = read_table(&dir.path().join("missing.csv")).unwrap_err();
    assert!(matches!(e, Error::Read { .. }) && e.is_bad_input());
    let p = write(dir.path(), "utf8.csv", b"a,b\n1,\xff\n");
    let e = read_table(&p).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("UTF-8"), "{e}");

    // summary: missing column and bad iterations
    let s = String::from_utf8(summary_bytes(&[summary("nominal", "ok", false)]).unwrap()).unwrap();
    let p = write(dir.path(), "s1.csv", s.replacen("peak_power", "peak_powr", 1).as_bytes());
    assert!(read_summary(&p).unwrap_err().to_string().contains("peak_power"));
    let p = write(dir.path(), "s2.csv", s.replacen(",17\n", ",1.5\n", 1).as_bytes());
    let m = read_summary(&p).unwrap_err().to_string();
    assert!(m.contains("iterations") && m.contains("line 2"), "{m}");

    // summary: a planner or a status word this build does not know
    let p = write(
        dir.path(),
        "s3.csv",
        s.replacen("paper,nominal,ok", "paper,newton,ok", 1).as_bytes(),
    );
    let e = read_summary(&p).unwrap_err();
    let want = format!(
        "{}: line 2, column planner: `newton` is not one of nominal, local, optimal",
        p.display()
    );
    assert!(e.is_bad_input());
    assert_eq!(e.to_string(), want);
    let p = write(
        dir.path(),
        "s4.csv",
        s.replacen("paper,nominal,ok", "paper,nominal,OK", 1).as_bytes(),
    );
    assert_eq!(
        read_summary(&p).unwrap_err().to_string(),
        format!(
            "{}: line 2, column status: `OK` is not one of ok, converged, max_iterations, infeasible, \
             numerical_error, singular_jacobian, singular_dependent, degenerate_zeta_law, limit_violated",
            p.display()
        )
    );
}

#[test]
fn read_table_reads_text() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "t.csv", b"a,b,c\n1,,x\n\"q,r\",2,y\n");
    let t = read_table(&p).unwrap();
    assert_eq!(t.headers, ["a", "b", "c"]);
    assert_eq!(t.rows, vec![vec!["1", "", "x"], vec!["q,r", "2", "y"]]);
    assert_eq!(t.column("c"), Some(2));
    assert_eq!(t.column("z"), None);
}
