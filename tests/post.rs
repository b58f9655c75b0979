//! Post-processing against independent references: synthetic records with known harmonics
//! (amplitudes and frequencies set by construction), the closed-form steady state of a
//! spring–mass under a pumping excitation (|C_k| / (m |ω² − (kΩ)² + 2iζωkΩ|) per harmonic), the
//! peak frequencies of Table 7 of papers/000, and the script functions end to end.

use boomdyn::excitation::route::LoadPoint;
use boomdyn::excitation::{Excitation, PumpingCondition};
use boomdyn::io::bdf::read_text;
use boomdyn::post::measured::compare_measured;
use boomdyn::post::peaks::{peaks, PeakOptions};
use boomdyn::post::plot::{svg, PlotOptions, MODE_COLOUR};
use boomdyn::post::spectrum::{Spectrum, SpectrumOptions, Window};
use boomdyn::post::stats;
use boomdyn::post::table::Cell;
use boomdyn::post::PostError;
use boomdyn::script::new_engine;
use boomdyn::script::response::ResponseHandle;
use boomdyn::solve::normal_modes::{normal_modes, Modes, ModesRequest};
use boomdyn::solve::periodic::{run_periodic, PeriodicOptions};
use boomdyn::solve::transient::{
    run_transient, Damping, ModalHistory, Response, Start, TransientOptions,
};
use nalgebra::{Complex, Vector3};
use plotters::style::RGBColor;
use rhai::Dynamic;
use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// The pumping frequency of papers/000 (Hz).
const F: f64 = 0.267;
/// Harmonic orders and amplitudes (m) of the synthetic signal.
const HARMONICS: [(u32, f64); 5] = [(1, 0.12), (2, 0.05), (3, 0.03), (5, 0.02), (6, 0.015)];

/// A response at one output `tip` (grid 7) with `x` in all three directions.
fn response(times: Vec<f64>, x: Vec<f64>, period: Option<f64>, natural_hz: Vec<f64>) -> Response {
    let zero = vec![0.0; times.len()];
    Response {
        times,
        points: vec![7],
        names: vec!["tip".into()],
        natural_hz,
        period,
        displacement: vec![[x.clone(), x.clone(), x]],
        velocity: vec![[zero.clone(), zero.clone(), zero.clone()]],
        acceleration: vec![[zero.clone(), zero.clone(), zero]],
        frame: "global".into(),
        static_error: None,
        residual: false,
        modal: ModalHistory {
            modes: 0,
            q: vec![],
            shapes: None,
        },
    }
}

/// The synthetic signal: a mean of 0.3 m plus the harmonics of `HARMONICS` with phases.
fn signal(t: f64) -> f64 {
    0.3 + HARMONICS
        .iter()
        .map(|&(k, a)| a * (2.0 * PI * k as f64 * F * t + 0.7 * k as f64).cos())
        .sum::<f64>()
}

/// `samples` + 1 times over `periods` pumping periods, both ends included (as `run_periodic`).
fn periodic_record(periods: usize, per_period: usize) -> Response {
    let n = periods * per_period;
    let times: Vec<f64> = (0..=n)
        .map(|j| j as f64 / (per_period as f64 * F))
        .collect();
    let x = times.iter().map(|&t| signal(t)).collect();
    response(times, x, Some(1.0 / F), vec![0.55, 1.66])
}

fn spectrum(r: &Response, window: Window) -> Spectrum {
    let o = SpectrumOptions {
        window,
        ..Default::default()
    };
    Spectrum::of_response(r, 7, 2, &o).unwrap()
}

#[test]
fn harmonics_over_whole_periods_are_exact_with_both_windows() {
    let r = periodic_record(5, 200);
    for window in [Window::Rectangular, Window::Hann] {
        let s = spectrum(&r, window);
        // 1001 samples close 5 periods: the last repeats the first and is left out.
        assert_eq!(s.frequency_hz.len(), 501);
        assert!((s.bin_hz() - F / 5.0).abs() < 1e-12);
        for &(k, a) in &HARMONICS {
            let bin = 5 * k as usize;
            assert!((s.frequency_hz[bin] / (k as f64 * F) - 1.0).abs() < 1e-12);
            assert!(
                (s.amplitude[bin] - a).abs() < 1e-12,
                "{window:?} k = {k}: {} vs {a}",
                s.amplitude[bin]
            );
        }
        // Rectangular: nothing between the lines; Hann: half a line on each neighbour.
        let between = s.amplitude[12];
        match window {
            Window::Rectangular => assert!(between < 1e-13, "{between}"),
            Window::Hann => assert!((s.amplitude[11] - 0.025).abs() < 1e-12),
        }
        assert!(s.amplitude[0] < 1e-12, "mean removed: {}", s.amplitude[0]);
        let found = peaks(
            &r,
            7,
            2,
            &SpectrumOptions {
                window,
                ..Default::default()
            },
            &PeakOptions {
                count: 5,
                max_hz: None,
            },
        )
        .unwrap();
        assert_eq!(found.len(), 5);
        for (p, &(k, a)) in found.iter().zip(&HARMONICS) {
            let h = p.harmonic.unwrap();
            assert_eq!(h.k, k);
            assert!((p.frequency_hz / h.frequency_hz - 1.0).abs() < 1e-12);
            assert!((p.amplitude / a - 1.0).abs() < 1e-10, "{window:?} {p:?}");
        }
    }
}

/// 1036 samples of 193 per period (5.37 periods): every line falls between bins. The largest bin of each line is the bin nearest
/// to it, and the refined peaks recover frequency and amplitude (Hann, within 1 %).
#[test]
fn harmonics_over_a_fraction_of_periods_with_the_hann_correction() {
    let (periods, per_period) = (5.37, 193.0);
    let n = (periods * per_period) as usize;
    let dt = 1.0 / (per_period * F);
    let times: Vec<f64> = (0..n).map(|j| j as f64 * dt).collect();
    let x = times.iter().map(|&t| signal(t)).collect();
    let r = response(times, x, None, vec![]);
    let s = spectrum(&r, Window::Hann);
    let df = s.bin_hz();
    assert!((df - 1.0 / (n as f64 * dt)).abs() < 1e-12);
    let found = peaks(
        &r,
        7,
        2,
        &SpectrumOptions::default(),
        &PeakOptions {
            count: 5,
            max_hz: None,
        },
    )
    .unwrap();
    for (p, &(k, a)) in found.iter().zip(&HARMONICS) {
        let f = k as f64 * F;
        // To the bin: the raw maximum is the bin nearest to the line.
        let nearest = (f / df).round() as usize;
        let around = &s.amplitude[nearest - 2..=nearest + 2];
        let top = around.iter().copied().fold(0.0, f64::max);
        assert_eq!(top, s.amplitude[nearest], "k = {k}: {around:?}");
        println!(
            "k = {k}: line {f:.5} Hz, refined {:.5} Hz ({:+.3} bins), amplitude {:.5} vs {a} ({:+.3} %)",
            p.frequency_hz,
            (p.frequency_hz - f) / df,
            p.amplitude,
            100.0 * (p.amplitude / a - 1.0)
        );
        assert!((p.frequency_hz - f).abs() < 0.05 * df);
        assert!((p.amplitude / a - 1.0).abs() < 0.01);
        assert_eq!((p.harmonic, p.mode), (None, None));
    }
}

#[test]
fn rms_and_peak_of_a_sine() {
    let (a, mean) = (0.13, 0.02);
    let per_period = 200;
    let times: Vec<f64> = (0..=5 * per_period)
        .map(|j| j as f64 / (per_period as f64 * F))
        .collect();
    let x = times
        .iter()
        .map(|&t| mean + a * (2.0 * PI * F * t).sin())
        .collect();
    let r = response(times, x, Some(1.0 / F), vec![]);
    let rms = stats::rms(&r, 7, 0).unwrap();
    assert!((rms - a / 2f64.sqrt()).abs() < 1e-14, "{rms}");
    // The crest falls on sample 50 of each period.
    assert!((stats::peak(&r, 7, 1).unwrap() - (mean + a)).abs() < 1e-14);
    assert_eq!(
        stats::rms(&r, 8, 0),
        Err(PostError::NoSeries {
            point: 8,
            direction: 0
        })
    );
}

#[test]
fn a_spectrum_needs_uniform_sampling() {
    let mut times: Vec<f64> = (0..64).map(|j| j as f64 * 0.1).collect();
    times[30] += 0.01;
    let x = times.iter().map(|&t| signal(t)).collect();
    let r = response(times, x, None, vec![]);
    let e = Spectrum::of_response(&r, 7, 0, &SpectrumOptions::default()).unwrap_err();
    assert!(matches!(e, PostError::NonUniform { index: 30, .. }), "{e}");
}

/// The periodic steady state of [`pumped_model`] with ζ = 0.02, output grid 1 named `tip`,
/// 8 periods of 256 samples.
fn pumped_spring_mass() -> (Response, Excitation, [f64; 3]) {
    let (modes, exc, f_n) = pumped_model();
    let r = run_periodic(
        &modes,
        &exc,
        &PeriodicOptions {
            modes: None,
            damping: Damping::Ratio(0.02),
            outputs: vec![1],
            periods: 8,
            samples_per_period: 256,
            statics: None,
        },
    )
    .unwrap()
    .with_names(vec!["tip".into()]);
    (r, exc, f_n)
}

/// Spring–mass on grid 1 (CELAS2 in X, Y, Z; CONM2): natural frequencies 0.545 Hz (Y), 1.6 Hz
/// (Z), 2.6 Hz (X). A pipe elbow at grid 1 between fixed grids 2 and 3 loads it at 7 MPa and
/// 0.267 Hz (12 harmonics). Returns the modes, the excitation and the frequencies X, Y, Z.
fn pumped_model() -> (Modes, Excitation, [f64; 3]) {
    const MASS: f64 = 1000.0;
    // Natural frequency of each direction X, Y, Z.
    let f_n = [2.6, 0.545, 1.6];
    let k: Vec<f64> = f_n.iter().map(|f| MASS * (2.0 * PI * f).powi(2)).collect();
    let deck = format!(
        "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.,,456\nGRID,2,,-1.,0.,0.,,123456\n\
         GRID,3,,0.,.70710678,.70710678,,123456\nCELAS2,10,{},1,1\nCELAS2,11,{},1,2\n\
         CELAS2,12,{},1,3\nCONM2,20,1,,{MASS}\nENDDATA\n",
        k[0], k[1], k[2]
    );
    let model = read_text(Path::new("pumped.bdf"), &deck).unwrap().model;
    let modes = normal_modes(
        &model,
        &ModesRequest {
            count: Some(3),
            ..Default::default()
        },
        &|_| {},
    )
    .unwrap();
    let mut condition = PumpingCondition::new(7.0e6, F);
    condition.harmonics = Some(12);
    let route = [
        (LoadPoint::node(2), Vector3::new(-1.0, 0.0, 0.0)),
        (LoadPoint::node(1), Vector3::zeros()),
        (
            LoadPoint::node(3),
            Vector3::new(0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2),
        ),
    ];
    let exc = Excitation::from_route(&route, &[0.0625], &condition).unwrap();
    (modes, exc, f_n)
}

/// The acceptance case of the response issue on a model small enough to check by hand: every
/// peak lies on a multiple of the pumping frequency with the amplitude of the closed-form
/// steady state of that harmonic, and the one next to a natural frequency is labelled with it.
#[test]
fn peaks_of_a_pumped_spring_mass_fall_on_harmonics_and_name_the_resonant_mode() {
    let (r, exc, f_n) = pumped_spring_mass();
    assert_eq!(r.natural_hz.len(), 3);
    let Excitation::Pumping(p) = &exc else {
        unreachable!()
    };
    let series = p.fourier(12);
    let at_grid_1 = exc
        .load_points()
        .iter()
        .position(|p| *p == LoadPoint::node(1))
        .unwrap();
    let big_omega = 2.0 * PI * F;
    for (d, f_d) in f_n.iter().enumerate() {
        let omega = 2.0 * PI * f_d;
        // Closed form per harmonic: u_k = C_k / (m (ω² − (kΩ)² + 2iζωkΩ)).
        let exact = |k: u32| -> f64 {
            let w = k as f64 * big_omega;
            let c = series.coefficients[k as usize - 1][at_grid_1][d];
            (c / Complex::new(omega * omega - w * w, 2.0 * 0.02 * omega * w)).norm() / 1000.0
        };
        for window in [Window::Rectangular, Window::Hann] {
            let found = peaks(
                &r,
                1,
                d,
                &SpectrumOptions {
                    window,
                    ..Default::default()
                },
                &PeakOptions {
                    count: 6,
                    max_hz: None,
                },
            )
            .unwrap();
            assert_eq!(found.len(), 6);
            for p in &found {
                let h = p.harmonic.unwrap();
                assert!(
                    (p.frequency_hz / h.frequency_hz - 1.0).abs() < 1e-9,
                    "{p:?}"
                );
                assert!((h.frequency_hz - h.k as f64 * F).abs() < 1e-12);
                let rel = p.amplitude / exact(h.k) - 1.0;
                assert!(rel.abs() < 1e-9, "dir {d} {window:?} k = {}: {rel:e}", h.k);
            }
        }
    }
    // Y: the second harmonic (0.534 Hz) is 2 % below the first mode (0.545 Hz, Y) and is
    // amplified 18-fold: it is the largest peak and is labelled with that mode.
    let y = peaks(
        &r,
        1,
        1,
        &SpectrumOptions::default(),
        &PeakOptions {
            count: 3,
            max_hz: None,
        },
    )
    .unwrap();
    let top = y[0];
    assert_eq!(top.harmonic.unwrap().k, 2);
    let m = top.mode.unwrap();
    assert_eq!(m.mode, 1);
    assert!((m.frequency_hz - 0.545).abs() < 1e-9);
    assert!((m.relative_difference - (2.0 * F / 0.545 - 1.0)).abs() < 1e-9);
    // Z: the sixth harmonic (1.602 Hz) next to the second mode (1.6 Hz).
    let z = peaks(
        &r,
        1,
        2,
        &SpectrumOptions::default(),
        &PeakOptions {
            count: 12,
            max_hz: None,
        },
    )
    .unwrap();
    let sixth = z.iter().find(|p| p.harmonic.unwrap().k == 6).unwrap();
    assert_eq!(sixth.mode.unwrap().mode, 2);
    // The summary's dominant frequency of Y is that peak.
    let summary = stats::summary(&r).unwrap();
    let row_y = &summary.rows[1];
    assert_eq!(row_y[1], Cell::Text("y".into()));
    assert_eq!(row_y[6], Cell::Int(2));
    assert_eq!(row_y[7], Cell::Int(1));
    println!("{summary}");
}

/// A long transient run (60 periods, from rest, a step of 0.01 s unrelated to the period): the
/// start-up has decayed (e^(−ζωt) < 3·10⁻⁷ for the slowest mode), the steady window holds 5
/// periods to within a step, and the Hann spectrum's largest peaks are those of the periodic
/// steady state: on the harmonics, with their amplitudes. The amplitudes differ by the transient
/// integrator's linear load interpolation, ≈ (kΩΔt)²/12 for harmonic k (0.23 % at k = 10).
#[test]
fn peaks_of_a_long_transient_run_match_the_periodic_steady_state() {
    let (modes, exc, _) = pumped_model();
    let (periodic, _, _) = pumped_spring_mass();
    let transient = run_transient(
        &modes,
        &exc,
        &TransientOptions {
            modes: None,
            dt: 0.01,
            duration: 60.0 / F,
            damping: Damping::Ratio(0.02),
            outputs: vec![1],
            start: Start::Rest,
            statics: None,
        },
    )
    .unwrap();
    let options = PeakOptions {
        count: 3,
        max_hz: None,
    };
    for d in 0..3 {
        let exact = peaks(&periodic, 1, d, &SpectrumOptions::default(), &options).unwrap();
        let found = peaks(&transient, 1, d, &SpectrumOptions::default(), &options).unwrap();
        let df = Spectrum::of_response(&transient, 1, d, &SpectrumOptions::default())
            .unwrap()
            .bin_hz();
        for (p, e) in found.iter().zip(&exact) {
            let h = p.harmonic.unwrap();
            println!(
                "dir {d} k = {}: {:.6} Hz ({:+.4} bins), amplitude {:.6e} vs {:.6e} ({:+.3} %)",
                h.k,
                p.frequency_hz,
                (p.frequency_hz - h.frequency_hz) / df,
                p.amplitude,
                e.amplitude,
                100.0 * (p.amplitude / e.amplitude - 1.0)
            );
            assert_eq!(h.k, e.harmonic.unwrap().k);
            assert!((p.frequency_hz - h.frequency_hz).abs() < 0.01 * df);
            assert!((p.amplitude / e.amplitude - 1.0).abs() < 0.005);
        }
    }
}

#[test]
fn the_plot_has_a_history_and_a_spectrum_per_direction_and_marks_the_modes() {
    let (r, _, _) = pumped_spring_mass();
    let text = svg(&r, &PlotOptions::default()).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    for dir in ["X", "Y", "Z"] {
        assert_eq!(text.matches(&format!("{dir}: displacement")).count(), 1);
        assert_eq!(
            text.matches(&format!("{dir}: amplitude spectrum")).count(),
            1
        );
    }
    for c in ["tip.ux", "tip.uy", "tip.uz"] {
        assert_eq!(text.matches(c).count(), 1, "{c}");
    }
    // All three natural frequencies lie below the default end of the axis (1.2 × 2.6 Hz): one
    // line each in each of the three spectra.
    let RGBColor(red, green, blue) = MODE_COLOUR;
    let colour = format!("#{red:02X}{green:02X}{blue:02X}");
    assert_eq!(text.matches(&colour).count(), 9, "{colour}");
    // With the axis ending at 2 Hz the 2.6 Hz mode is left out.
    let short = svg(
        &r,
        &PlotOptions {
            max_hz: Some(2.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(short.matches(&colour).count(), 6);
}

/// A directory removed when the test ends.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("boomdyn-post-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Table 7 of papers/000 (Y row): simulated peaks at 0.193, 0.266, 0.533, 0.80, 0.966 Hz, a
/// synthetic "measured" spectrum with peaks at 0.187, 0.242, 0.476, 0.672, 0.938 Hz, and the
/// published differences 3.1, 9.0, 10.7, 16.0, 2.9 %.
fn table_7_record() -> Response {
    // 1000 s at 0.1 s: bins of 0.001 Hz, every simulated peak on a bin.
    let times: Vec<f64> = (0..10_000).map(|j| j as f64 * 0.1).collect();
    let sim = [0.193, 0.266, 0.533, 0.80, 0.966];
    let x = times
        .iter()
        .map(|&t| {
            sim.iter()
                .enumerate()
                .map(|(i, f)| (1.0 - 0.1 * i as f64) * (2.0 * PI * f * t).sin())
                .sum()
        })
        .collect();
    response(times, x, None, vec![])
}

/// Lorentzian peaks at the Table 7 test frequencies on a 0.001 Hz grid.
fn write_measured(path: &Path) {
    let exp = [0.187, 0.242, 0.476, 0.672, 0.938];
    let mut text = String::from("# synthetic test spectrum\nfrequency_hz,amplitude\n");
    for j in 1..1500 {
        let f = j as f64 * 0.001;
        let a: f64 = exp
            .iter()
            .map(|f0| 0.01 / (1.0 + ((f - f0) / 0.003).powi(2)))
            .sum();
        text.push_str(&format!("{f},{a}\n"));
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn comparison_with_a_measured_spectrum_reproduces_table_7() {
    let dir = TempDir::new("table7");
    let path = dir.0.join("measured.csv");
    write_measured(&path);
    let r = table_7_record();
    let t = compare_measured(
        &r,
        7,
        1,
        &path,
        &SpectrumOptions::default(),
        &PeakOptions {
            count: 5,
            max_hz: None,
        },
    )
    .unwrap();
    println!("{t}");
    let published = [3.1, 9.0, 10.7, 16.0, 2.9];
    assert_eq!(t.rows.len(), 5);
    for (row, d) in t.rows.iter().zip(published) {
        let Cell::Number(diff) = row[3] else {
            panic!("{row:?}")
        };
        assert!((diff - d).abs() <= 0.05, "{row:?} vs {d}");
    }
    // A file that does not read names itself.
    let missing = dir.0.join("none.csv");
    let e = compare_measured(
        &r,
        7,
        1,
        &missing,
        &SpectrumOptions::default(),
        &PeakOptions {
            count: 5,
            max_hz: None,
        },
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with(&missing.display().to_string()),
        "{e}"
    );
}

fn eval<T: Clone + 'static>(r: &Response, script: &str) -> Result<T, String> {
    let engine = new_engine(Arc::new(AtomicBool::new(false)));
    let mut scope = rhai::Scope::new();
    scope.push("r", ResponseHandle(Arc::new(r.clone())));
    engine
        .eval_with_scope::<T>(&mut scope, script)
        .map_err(|e| e.to_string())
}

#[test]
fn script_functions() {
    let r = periodic_record(5, 200);
    let dir = TempDir::new("script");
    let n: i64 = eval(&r, r#"r.spectrum("tip", "z").amplitude.len()"#).unwrap();
    assert_eq!(n, 501);
    let a: f64 = eval(
        &r,
        r#"r.spectrum(7, "z", #{ window: "none" }).amplitude[10]"#,
    )
    .unwrap();
    assert!((a - 0.05).abs() < 1e-12);
    let k: i64 = eval(&r, r#"r.peaks("tip", "z", 3)[1].harmonic"#).unwrap();
    assert_eq!(k, 2);
    let mode: i64 = eval(&r, r#"r.peaks("tip", "z", 3, #{ max_hz: 0.4 })[0].mode"#).unwrap();
    assert_eq!(mode, 1);
    let u: f64 = eval(&r, r#"r.rms("tip", "x")"#).unwrap();
    let exact = (HARMONICS.iter().map(|(_, a)| a * a / 2.0).sum::<f64>()).sqrt();
    assert!((u - exact).abs() < 1e-12);
    let table: String = eval(&r, r#"r.peaks_table("tip", "z", 2).to_string()"#).unwrap();
    assert!(
        table.starts_with("peaks of tip.z\n\n| peak | frequency_hz |"),
        "{table}"
    );
    let summary: String = eval(&r, "r.summary().to_markdown()").unwrap();
    assert_eq!(summary.lines().count(), 2 + 2 + 3, "{summary}");
    // Files.
    let csv = dir.0.join("s.csv");
    let svg_path = dir.0.join("s.svg");
    let peaks_csv = dir.0.join("p.csv");
    let measured = dir.0.join("m.csv");
    write_measured(&measured);
    let pairs: i64 = eval(
        &r,
        &format!(
            r#"r.spectrum_csv("{}");
               r.plot("{}", #{{ max_hz: 2.0 }});
               r.peaks_table("tip", "y", 4).to_csv("{}");
               r.compare_measured("{}", #{{ point: "tip", dir: "y", peaks: 3 }}).rows().len()"#,
            csv.display(),
            svg_path.display(),
            peaks_csv.display(),
            measured.display()
        ),
    )
    .unwrap();
    assert_eq!(pairs, 3);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("frequency_hz,tip.ux,tip.uy,tip.uz\n"));
    assert_eq!(text.lines().count(), 502);
    assert!(std::fs::read_to_string(&svg_path)
        .unwrap()
        .contains("Z: amplitude spectrum"));
    let peaks_text = std::fs::read_to_string(&peaks_csv).unwrap();
    assert_eq!(peaks_text.lines().count(), 5);
    // Errors name the function and the argument.
    for (script, expected) in [
        (
            r#"r.spectrum("tip", "z", #{ window: "hamming" })"#,
            "spectrum: argument `window` must be \"hann\" or \"none\", got \"hamming\"",
        ),
        (
            r#"r.peaks("mast", "z", 3)"#,
            "peaks: argument `point` must be one of the outputs (tip), got mast",
        ),
        (
            r#"r.peaks("tip", "w", 3)"#,
            "peaks: argument `direction` must be \"x\", \"y\" or \"z\", got w",
        ),
        (
            r#"r.peaks("tip", "z", 0)"#,
            "peaks: argument `n` must be a positive number of peaks, got 0",
        ),
        (
            r#"r.compare_measured("m.csv", #{ dir: "y" })"#,
            "compare_measured: argument `point` must be an output of the response (required)",
        ),
    ] {
        let e = eval::<Dynamic>(&r, script).unwrap_err();
        assert!(e.contains(expected), "{script}: {e}");
    }
}
