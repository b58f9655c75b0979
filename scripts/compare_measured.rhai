// Simulated against measured tip spectra, as Table 7 of papers/000: the five largest peaks of
// the simulated Y and Z spectra of the 56 m class truck (models/cpt56, horizontal) pumping at 0.267 Hz
// (the test ran at 0.25–0.30 Hz), paired with the measured peaks, differences in %.
// The measured peaks are those the paper publishes (models/cpt56/table7_measured_*.csv).
//
//   boomdyn run scripts/compare_measured.rhai          (writes out/compare_measured_*.md/.csv)

let m = load_model("models/cpt56/cpt56.bdf");
set_posture(m, "horizontal");
let modes = run_modal(m, #{ count: 20 });
let exc = load_excitation(m, #{ pressure_mpa: 7.0, frequency_hz: 0.267 });
// A transient from rest, as a measurement sees it: the start-up vibration at the natural
// frequencies is still there beside the pumping harmonics.
let r = run_transient(m, exc, #{ modes: modes, dt: 0.02, duration: 60.0, damping: 0.02, outputs: ["tip"] });
for d in ["y", "z"] {
    let t = r.compare_measured(`models/cpt56/table7_measured_${d}.csv`, #{ point: "tip", dir: d, peaks: 5, max_hz: 1.5 });
    t.to_csv(`out/compare_measured_${d}.csv`);
    write_text(`out/compare_measured_${d}.md`, t.to_markdown());
    print(t);
}
